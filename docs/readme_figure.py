"""Draws docs/raw_vs_filtered.png, the README's picture: the KERAAL Kinect v2 trial CTK
raw and through kinfilter. Run: .venv/bin/python docs/readme_figure.py [OUT.png]"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # a file, no window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import kinfilter  # noqa: E402
from kinfilter import datasets  # noqa: E402
from kinfilter.formats.skeletons import HIERARCHIES  # noqa: E402

def main() -> None:
    recording = kinfilter.read(datasets.keraal("Kinect", "CTK"))
    trajectory = kinfilter.Filter(recording.profile).filter_sequence(
        recording.positions_m, recording.confidence, recording.timestamps_s)
    names = list(recording.joint_names)
    # The frame the filter corrects most: the raw forearm's collapse at 2.7 s.
    moved = np.linalg.norm(trajectory.positions_m - recording.positions_m, axis=2).max(axis=1)
    frame_index = int(np.argmax(moved))
    figure, (skeleton, lengths) = plt.subplots(1, 2, figsize=(10, 4.2), gridspec_kw={"width_ratios": [1, 1.6]})
    for positions, colour, label in ((recording.positions_m, "tab:red", "raw Kinect v2"),
                                     (trajectory.positions_m, "tab:blue", "kinfilter")):
        frame = positions[frame_index]
        for joint, parent in HIERARCHIES["kinect_v2"][1:]:
            a, b = frame[names.index(parent)], frame[names.index(joint)]
            skeleton.plot([a[0], b[0]], [a[1], b[1]], color=colour, lw=2, alpha=0.8)
        skeleton.plot(frame[:, 0], frame[:, 1], "o", color=colour, ms=3, label=label)
    skeleton.set_aspect("equal")
    skeleton.set_title(f"{recording.timestamps_s[frame_index]:.2f} s, the frame corrected most")
    skeleton.set_xlabel("x (m)")
    skeleton.set_ylabel("y (m)")
    skeleton.legend(loc="center right", fontsize=8)
    t = recording.timestamps_s
    for joints, style in ((("ElbowRight", "WristRight"), "-"), (("ShoulderRight", "ElbowRight"), "--")):
        i, j = names.index(joints[0]), names.index(joints[1])
        bone = "forearm" if joints[1] == "WristRight" else "upper arm"
        for positions, colour, label in ((recording.positions_m, "tab:red", "raw"),
                                         (trajectory.positions_m, "tab:blue", "kinfilter")):
            length = np.linalg.norm(positions[:, j] - positions[:, i], axis=1) * 1000
            lengths.plot(t, length, style, color=colour, label=f"right {bone}, {label}")
    lengths.set_xlabel("time (s)")
    lengths.set_ylabel("bone length (mm)")
    lengths.set_title("bone lengths: raw vary, filtered keep the learned length")
    lengths.legend(fontsize=8, ncol=2)
    figure.suptitle("KERAAL G3-Kinect-CTK-P1T1, raw and filtered")
    figure.tight_layout()
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent / "raw_vs_filtered.png"
    figure.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
