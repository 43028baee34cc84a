"""The report's PNG figures (Figs. 6-8 analogues, the skeletons at telling frames, the arm joints
over time), drawn off screen with matplotlib, which is imported when a figure is drawn."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

from kinfilter import _core
from kinfilter.evaluation import experiment1, experiment2
from kinfilter.evaluation.aggregate import DEFAULT_STREAM

# The KERAAL trials' tracker layout (read with the keraal_kinect format).
KERAAL_PROFILE = "kinect_v2"


def _canvas(size: Tuple[float, float]):
    """A matplotlib figure drawn off screen (Agg): imported here, when a report is drawn."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as error:
        raise ImportError("the evaluation reports draw with matplotlib: pip install 'kinfilter[report]'") from error

    figure = Figure(figsize=size, dpi=110)
    FigureCanvasAgg(figure)
    return figure


def _figure():
    figure = _canvas((8, 4.2))
    return figure, figure.add_subplot(1, 1, 1)


def _save(figure, axes, path: Path, title: str, xlabel: str, ylabel: str) -> Path:
    axes.set_title(title, fontsize=10)
    axes.set_xlabel(xlabel)
    axes.set_ylabel(ylabel)
    axes.grid(alpha=0.3)
    axes.legend(fontsize=8, loc="best")
    figure.tight_layout()
    figure.savefig(path)
    return path


def trial_figures(result, name: str, trial, simulated_streams, out_dir: Path) -> Dict[str, Path]:
    """The plots of a paired trial (``name``) through Experiment 1 and the simulated failures on it."""
    names = list(result.joint_names)
    bones = experiment1.bone_joints(KERAAL_PROFILE)
    t = result.tracker_timestamps
    figures = {}
    figure, axes = _figure()
    elbow, wrist = bones["forearm_right"]
    axes.plot(t, experiment1.lengths(result.streams["raw"].positions_m, names, (elbow, wrist)) * 1e3,
              lw=0.8, label="raw Kinect v2")
    bone = list(bones).index("forearm_right")
    for stream in ("fixed_lengths", DEFAULT_STREAM):
        if stream in result.streams:
            axes.plot(t, result.streams[stream].bone_lengths_m[:, bone] * 1e3, lw=1.5, label=f"model, {stream}")
    truth = result.truth.joints
    if elbow in truth and wrist in truth:
        length = np.linalg.norm(truth[wrist] - truth[elbow], axis=1) * 1e3
        axes.plot(result.truth.timestamps_s + result.alignment.shift_s, length, lw=0.8, color="k", label="ground truth (SCoRE)")
    figures["fig6"] = _save(figure, axes, out_dir / "fig6_forearm_right.png",
                            f"Right forearm length, KERAAL {name} (Fig. 6)", "time (s)", "length (mm)")

    figure, axes = _figure()
    camera = result.alignment.transform[:3, 3]
    t_ref = result.truth.timestamps_s
    joint = "WristLeft" if "WristLeft" in truth else next(j for j in experiment2.HANDS + experiment2.ELBOWS if j in truth)
    axes.plot(t_ref, experiment2.camera_distances(truth[joint], camera), color="k", lw=1.2, label=f"{joint}, ground truth")
    for stream in ("raw", DEFAULT_STREAM):
        if stream in result.aligned:
            axes.plot(t_ref, experiment2.camera_distances(result.aligned[stream][:, names.index(joint)], camera),
                      lw=0.9, label=f"{joint}, {stream}")
    torso = [j for j in experiment2.TORSO_JOINTS if j in truth]
    axes.plot(t_ref, experiment2.camera_distances(np.mean([truth[j] for j in torso], axis=0), camera),
              ls="--", color="gray", label="torso (ground truth)")
    figures["fig7"] = _save(figure, axes, out_dir / "fig7_camera_distance.png",
                            f"Camera-joint distance, KERAAL {name} (Fig. 7/8 analogue)", "time (s)", "distance (m)")
    figures["fig8"] = camera_distance_figure(out_dir / "fig8_simulated_hand.png", trial, simulated_streams,
                                             f"SIMULATED failures on KERAAL {name}: camera distance of the left hand")
    frames = telling_frames(result)
    figures["poses"] = _pose_figure(result, out_dir / "poses_telling_frames.png", name, frames)
    figures["arm_trajectories"] = _arm_trajectories_figure(result, out_dir / "arm_joint_trajectories.png", name)
    return figures


def _view_axes(result) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Axes of the reference frame (z up) as the camera sees the performer: ``right`` across
    the camera's view, ``away`` from the camera horizontally, ``up``."""
    camera = result.alignment.transform[:3, 3]
    truth = result.truth.joints
    centre = np.nanmean(np.concatenate([truth[j] for j in experiment1.ARM_JOINTS if j in truth]), axis=0)
    up = np.array([0.0, 0.0, 1.0])
    away = centre - camera
    away[2] = 0.0
    away /= np.linalg.norm(away)
    return np.cross(away, up), away, up


@dataclasses.dataclass(frozen=True)
class TellingFrame:
    """A reference frame the pose picture shows: its index, the joint to point at (index into the
    tracker's joints, or None) and the caption."""

    frame: int
    joint: Optional[int]
    caption: str


def telling_frames(result, stream: str = DEFAULT_STREAM) -> List[TellingFrame]:
    """Reference frames that show what the filter does: the one where the raw tracker's arm
    joints are farthest from the ground truth (mean over the arm joints), and the one where the
    filter moved a joint farthest from the raw tracker's."""
    names = list(result.joint_names)
    truth = result.truth.joints
    arm = [j for j in experiment1.ARM_JOINTS if j in truth]
    raw, out = result.aligned["raw"], result.aligned[stream]
    errors = np.stack([np.linalg.norm(raw[:, names.index(j)] - truth[j], axis=1) for j in arm], axis=1)
    with np.errstate(invalid="ignore"):
        frame_error = np.where(np.isfinite(errors).all(axis=1), errors.mean(axis=1), -np.inf)
    moved = np.linalg.norm(out - raw, axis=2)
    moved[~np.isfinite(moved)] = -np.inf
    worst = int(np.argmax(frame_error))
    most, joint = np.unravel_index(int(np.argmax(moved)), moved.shape)
    t = result.truth.timestamps_s
    return [
        TellingFrame(worst, None, f"worst raw frame (t = {t[worst]:.2f} s): raw arm joints\n"
                                  f"{frame_error[worst] * 1e3:.0f} mm from the ground truth on average"),
        TellingFrame(int(most), int(joint), f"largest correction (t = {t[most]:.2f} s): {stream}\nmoved {names[joint]} "
                                            f"{moved[most, joint] * 1e3:.0f} mm from the raw joint"),
    ]


# How each skeleton of a pose picture is drawn: colour, line width, marker.
POSE_STYLES = {"raw": ("#8c8c8c", 1.2, "o"), DEFAULT_STREAM: ("#1f6fd1", 2.0, "o"), "ground truth": ("black", 1.2, "s")}


def _pose_figure(result, path: Path, trial: str, frames: List[TellingFrame], stream: str = DEFAULT_STREAM) -> Path:
    """Raw, filtered and ground-truth skeletons at the telling frames, from the camera and from
    the side, in the reference frame."""
    names = list(result.joint_names)
    profile = _core.profile(KERAAL_PROFILE)
    right, away, up = _view_axes(result)
    truth = result.truth.joints
    figure = _canvas((9, 4.4 * len(frames)))
    axes = figure.subplots(len(frames), 2, squeeze=False)
    for row, chosen in enumerate(frames):
        k = chosen.frame
        skeletons = {"raw": result.aligned["raw"][k], stream: result.aligned[stream][k],
                     "ground truth": np.array([truth[j][k] if j in truth else np.full(3, np.nan) for j in names])}
        centre = np.nanmean(skeletons["raw"], axis=0)
        for column, (horizontal, label) in enumerate(((right, "across the camera's view (m)"),
                                                      (away, "away from the camera (m)"))):
            ax = axes[row, column]
            for name, pose in skeletons.items():
                colour, width, marker = POSE_STYLES[name]
                x, y = (pose - centre) @ horizontal, (pose - centre) @ up
                for a, b in profile.bones:
                    ax.plot([x[a], x[b]], [y[a], y[b]], color=colour, lw=width)
                ax.plot(x, y, marker, color=colour, ms=3, ls="none",
                        label=f"filtered ({name})" if name == stream else name)
            if chosen.joint is not None:
                raw, out = ((skeletons[n][chosen.joint] - centre) for n in ("raw", stream))
                ax.annotate("", xy=(out @ horizontal, out @ up), xytext=(raw @ horizontal, raw @ up),
                            arrowprops={"arrowstyle": "->", "color": "#d62728", "lw": 1.5})
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xlabel(label)
            ax.set_ylabel("up (m)")
            ax.grid(alpha=0.3)
            ax.set_title(("from the camera: " if column == 0 else "from the side: ") + chosen.caption, fontsize=8)
        axes[row, 0].legend(fontsize=8, loc="best")
    figure.suptitle(f"Skeletons at telling frames, KERAAL {trial}\n(ground truth: the SCoRE joint centres the ART "
                    "targets give)", fontsize=10)
    figure.tight_layout()
    figure.savefig(path)
    return path


def _arm_trajectories_figure(result, path: Path, trial: str, stream: str = DEFAULT_STREAM) -> Path:
    """Each arm joint's position over time along the camera's axes: raw, filtered, ground truth."""
    names = list(result.joint_names)
    right, away, up = _view_axes(result)
    truth = result.truth.joints
    t = result.truth.timestamps_s
    figure = _canvas((11, 9))
    axes = figure.subplots(3, 2, sharex=True)
    for column, side in enumerate(("Right", "Left")):
        for row, part in enumerate(("Shoulder", "Elbow", "Wrist")):
            joint = part + side
            ax = axes[row, column]
            for axis, colour, axis_name in ((right, "C3", "across"), (away, "C2", "away"), (up, "C0", "up")):
                raw = result.aligned["raw"][:, names.index(joint)] @ axis
                out = result.aligned[stream][:, names.index(joint)] @ axis
                ax.plot(t, raw - np.nanmean(raw), color=colour, lw=0.8, alpha=0.5, ls="--", label=f"{axis_name}, raw")
                ax.plot(t, out - np.nanmean(raw), color=colour, lw=1.4, label=f"{axis_name}, {stream}")
                if joint in truth:
                    ax.plot(t, truth[joint] @ axis - np.nanmean(raw), color="black", lw=0.7, ls=":",
                            label="ground truth" if axis_name == "up" else None)
            ax.set_title(joint, fontsize=9)
            ax.grid(alpha=0.3)
            ax.set_ylabel("m, from the raw mean")
        axes[2, column].set_xlabel("time (s)")
    axes[0, 0].legend(fontsize=7, ncol=2, loc="best")
    figure.suptitle(f"Arm joints over time, raw against {stream}, KERAAL {trial} "
                    "(along the camera's axes: across its view, away from it, up)", fontsize=10)
    figure.tight_layout()
    figure.savefig(path)
    return path


def camera_distance_figure(path: Path, trial, streams, title: str) -> Path:
    names = list(trial.clean.joint_names)
    t = trial.clean.timestamps_s
    hand = names.index("WristLeft")
    figure, axes = _figure()
    axes.plot(t, np.linalg.norm(trial.clean.positions_m[:, hand], axis=1), color="k", lw=1.2, label="clean")
    for stream in ("raw", DEFAULT_STREAM, "fixed_lengths"):
        if stream in streams:
            axes.plot(t, np.linalg.norm(streams[stream].positions_m[:, hand], axis=1), lw=0.9,
                      label="simulated tracker" if stream == "raw" else stream)
    torso = np.mean([trial.clean.positions_m[:, names.index(j)] for j in experiment2.TORSO_JOINTS], axis=0)
    axes.plot(t, np.linalg.norm(torso, axis=1), ls="--", color="gray", label="torso (clean)")
    hidden = trial.events["hidden"][:, hand]
    if hidden.any():
        low, high = axes.get_ylim()
        axes.fill_between(t, low, high, where=hidden, color="orange", alpha=0.15, label="hand hidden")
    return _save(figure, axes, Path(path), title, "time (s)", "distance from the camera (m)")
