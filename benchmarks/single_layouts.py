"""The paper's "w/o curriculum" columns: train in one layout (curriculum=single), validate on V1..V9.

    python benchmarks/single_layouts.py [--layouts t1 t2 t3 t4] [--rounds 2] [-- extra overrides]

Prints one JSON object per layout (final success per V, frames, wall seconds) and a Markdown table.
Runs are recorded in MLflow like any `fbcl train` (tracking URI as usual).
"""

from __future__ import annotations

import argparse
import json
import sys
import time


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--layouts", nargs="+", default=["t1", "t2", "t3", "t4"])
    parser.add_argument("--rounds", type=int, default=2, help="training rounds (agent.frames_per_round each)")
    parser.add_argument("overrides", nargs="*", help="extra Hydra overrides")
    args = parser.parse_args()

    from fbcl.config.loader import load_config
    from fbcl.training import train

    rows = []
    for name in args.layouts:
        cfg = load_config(
            ["curriculum=single", f"obstacles={name}", f"curriculum.max_rounds={args.rounds}", *args.overrides]
        )
        start = time.perf_counter()
        result = train(cfg)
        row = {
            "layout": name.upper(),
            "rounds": result.rounds,
            "frames": result.frames,
            "wall_s": round(time.perf_counter() - start, 1),
            "final": result.final,
            "mean_success_rate": result.mean_success_rate,
            "run_id": result.run_id,
        }
        rows.append(row)
        sys.stdout.write(json.dumps(row) + "\n")
        sys.stdout.flush()
    envs = list(rows[0]["final"]) if rows else []
    sys.stdout.write("\n| trained in | " + " | ".join(envs) + " | mean | frames | wall s |\n")
    sys.stdout.write("|---" * (len(envs) + 4) + "|\n")
    for row in rows:
        cells = " | ".join(f"{100 * row['final'][e]:.1f}%" for e in envs)
        sys.stdout.write(
            f"| {row['layout']} | {cells} | {100 * row['mean_success_rate']:.1f}% | "
            f"{row['frames']} | {row['wall_s']} |\n"
        )


if __name__ == "__main__":
    main()
