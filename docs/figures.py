"""Draws the evaluation page's two figures from the JSON of `kinfilter bench --json
benchmarks/bench.json`: each stage's part (the ablation's mean arm-joint error as a ratio to the
raw tracker's, per KERAAL trial) and each stream's median cost a frame. Run:
.venv/bin/python docs/figures.py [BENCH_JSON] [--out FOLDER]  (defaults: benchmarks/bench.json,
docs/img)."""

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # a file, no window
import matplotlib.pyplot as plt  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
# The ablation's rows in the order the evaluation's tables have them (docs/evaluation.md).
STAGES = [
    ("stage_tracker_confidence", "Algorithms 1 and 2, tracker's confidence only"),
    ("stage_model_confidence", "+ the model's trust"),
    ("stage_stand_in_predict", "+ predicting stand-in instead of hold"),
    ("stage_smoother", "trust, hold, + smoother"),
    ("adaptive_lengths", "the defaults: + the performer's bones"),
    ("stage_placement_angles", "the defaults with placement \"angles\""),
]


def _trial(recording: dict) -> str:
    return recording["recording"].split("-")[2]  # G3-Kinect-CTK-... -> CTK


def ablation(bench: dict, out: Path) -> Path:
    recordings = [r for r in bench["recordings"] if r.get("reference")]
    figure, axes = plt.subplots(figsize=(9, 4.2))
    width = 0.8 / len(STAGES)
    for k, (stream, label) in enumerate(STAGES):
        values = [r["streams"][stream]["accuracy"]["error_ratio"] for r in recordings]
        axes.bar([t + (k - (len(STAGES) - 1) / 2) * width for t in range(len(recordings))], values, width,
                 label=label)
    axes.axhline(1.0, color="black", lw=1, ls="--")
    axes.set_xticks(range(len(recordings)), [_trial(r) for r in recordings])
    axes.set_ylabel("mean arm-joint error (x raw)")
    axes.set_ylim(0.6, 1.2)
    axes.set_title("Each stage's part (below 1: nearer the truth than the tracker)")
    axes.legend(fontsize=8, loc="upper right", ncol=2)
    figure.tight_layout()
    path = out / "ablation.png"
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path


def cost(bench: dict, out: Path) -> Path:
    recordings = bench["recordings"]
    streams = list(recordings[0]["streams"])
    figure, axes = plt.subplots(figsize=(9, 5.5))
    height = 0.8 / len(recordings)
    for k, recording in enumerate(recordings):
        values = [recording["streams"][s]["frame_us"]["median"] if s in recording["streams"] else 0.0
                  for s in streams]
        axes.barh([i + (k - (len(recordings) - 1) / 2) * height for i in range(len(streams))], values, height,
                  label=_trial(recording))
    axes.set_yticks(range(len(streams)), streams, fontsize=8)
    axes.invert_yaxis()
    axes.set_xscale("log")
    axes.set_xlabel("median wall time a frame (µs, log scale)")
    machine = bench["machine"]
    axes.set_title(f"Cost a frame, timed inside the C++ core ({machine['cores']} cores, {machine['cpu']})",
                   fontsize=10)
    axes.legend(fontsize=8)
    figure.tight_layout()
    path = out / "cost.png"
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("bench", nargs="?", type=Path, default=REPO / "benchmarks" / "bench.json")
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "img")
    args = parser.parse_args()
    bench = json.loads(args.bench.read_text(encoding="utf-8"))
    args.out.mkdir(parents=True, exist_ok=True)
    for path in (ablation(bench, args.out), cost(bench, args.out)):
        print(path)


if __name__ == "__main__":
    main()
