"""Filter outputs (positions, angles, flags, bone lengths, times) of every kinfilter_variants config on the
KERAAL C-0 Kinect trials, the Azure recording and the CMU walk, written to one .npz (argv[1]);
with argv[2], compared against that earlier file."""
import sys
import numpy as np
import kinfilter
from kinfilter import _core, datasets
from kinfilter.evaluation import simulate, streams

recordings = {t: kinfilter.read(datasets.keraal("Kinect", t)) for t in datasets.KERAAL_TRIALS}
recordings["azure"] = kinfilter.read(datasets.path("azure_kinect/azure_positions.csv"))
recordings["cmu"] = simulate.cmu_clean(kinfilter.read(datasets.path("cmu_mocap/scaled_131_01.bvh")))
out = {}
for rname, rec in recordings.items():
    for vname, (learn, placement, overrides) in streams.kinfilter_variants().items():
        config = dict(overrides)
        if placement is not None:
            config["placement"] = placement
        f = kinfilter.Filter(rec.profile, config=config, learn=learn)
        t = f.filter_sequence(rec.positions_m, rec.confidence, rec.timestamps_s)
        for field in ("positions_m", "joint_angles_rad", "flags", "bone_lengths_m", "timestamps_s"):
            out[f"{rname}/{vname}/{field}"] = np.asarray(getattr(t, field))
        swaps = int(((np.asarray(t.flags) & int(_core.JointFlag.swap_repaired)) != 0).sum())
        print(rname, vname, "swap_repaired joints:", swaps, flush=True)
np.savez_compressed(sys.argv[1], **out)
if len(sys.argv) > 2:
    before = np.load(sys.argv[2])
    differ = [k for k in out if k not in before or before[k].shape != out[k].shape
              or before[k].tobytes() != out[k].tobytes()]
    print("keys", len(out), "differ", len(differ), differ[:20])
