// Runs a performer learned in Python on a recording, as robot firmware would: loads the file
// `kinfilter calibrate` wrote, filters a KERAAL Kinect v2 recording with that model, and checks
// every output pose has the learned bone lengths.
//   embed_performer PERFORMER.toml RECORDING.txt
// A performer file comes from a recording, e.g. with the KERAAL CTK trial (kinfilter data says
// where it is):
//   kinfilter calibrate G3-Kinect-CTK-P1T1-Unknown-C-0.txt --out ctk_performer.toml
#include <kinfilter/keraal.hpp>
#include <kinfilter/performer.hpp>
#include <kinfilter/pose_filter.hpp>

#include <cmath>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  using namespace kinfilter;
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s PERFORMER.toml RECORDING.txt\n", argv[0]);
    return 2;
  }
  try {
    const Performer performer = load_performer(argv[1]);
    const SkeletonProfile& skeleton = profile(performer.profile);
    PoseFilter filter(skeleton, performer.model, performer.config);
    std::printf("performer: %s, height %.3f m (%s), forearm_right %.4f m\n", performer.profile.c_str(),
                performer.height_m, performer.height_source.c_str(), performer.model.bone_lengths_m[3]);

    double worst_error_m = 0.0;
    int poses = 0;
    const auto check = [&](const std::vector<Pose>& out) {
      for (const Pose& pose : out) {
        for (int limb = 0; limb < kLimbCount; ++limb) {
          const LimbJoints& j = skeleton.limbs[limb];
          const int joints[3] = {j.root, j.middle, j.end};
          for (int k = 0; k < 2; ++k) {
            const double length = (pose.positions.row(joints[k + 1]) - pose.positions.row(joints[k])).norm();
            worst_error_m = std::max(worst_error_m, std::abs(length - performer.model.bone_lengths_m[2 * limb + k]));
          }
        }
        ++poses;
      }
    };
    const std::vector<PositionsMatrix> frames = read_keraal_kinect(argv[2]);
    for (const PositionsMatrix& frame : frames) check(filter.update(frame));
    check(filter.flush());
    std::printf("%d poses, worst bone length error %.3g m\n", poses, worst_error_m);
    if (poses != static_cast<int>(frames.size()) || worst_error_m > 1e-9) return 1;
    std::printf("learned bone lengths kept\n");
  } catch (const std::exception& error) {
    std::fprintf(stderr, "embed_performer: %s\n", error.what());
    return 2;
  }
  return 0;
}
