"""A map with predictions, drawn with matplotlib: the Python counterpart of `catf render`.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/plot_predictions.py \
        --map map.osm --tracks vehicle_tracks_000.csv --frame 100 --out predictions.png

The default model (or --model FILE, --model cv) predicts every agent present at --frame; --pred
NPZ draws saved predictions instead (trajectories (N, K, T, 2), confidences (N, K)). Each
agent's hypotheses are drawn by confidence (darker: more confident), its history in grey, and
every waypoint that is not drivable as a red cross. --agent ID centres a view of --view metres on
one agent; otherwise the whole map is shown.
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

import catf  # noqa: E402


def predict(args, m, tracks):
    model = catf.Predictor.constant_velocity() if args.model == "cv" else catf.Predictor.load(args.model)
    f = model.predict(m, tracks, args.frame)
    return f.trajectories, f.confidences, f.agent_ids


def draw_map(ax, m):
    rings = [p.outer for p in m.polygons] + [h for p in m.polygons for h in p.holes]
    holes = len(rings) - len(m.polygons)
    colours = ["#d9d9d9"] * len(m.polygons) + ["white"] * holes
    ax.add_collection(PolyCollection(rings, facecolors=colours, edgecolors="#a0a0a0", linewidths=0.3))


def draw_history(ax, tracks, agent_ids, frame, steps=10):
    ids = np.array(tracks.track_ids)[tracks.track]
    recent = (tracks.frame_id > frame - steps) & (tracks.frame_id <= frame) & np.isin(ids, agent_ids)
    for agent in agent_ids:
        rows = recent & (ids == agent)
        ax.plot(tracks.x[rows], tracks.y[rows], color="0.4", linewidth=2.0, solid_capstyle="round")


def draw_predictions(ax, index, trajectories, confidences):
    cmap = plt.get_cmap("Blues")
    for a in range(len(trajectories)):
        for k in np.argsort(confidences[a])[::-1]:  # the most confident on top
            c = confidences[a, k]
            ax.plot(*trajectories[a, k].T, color=cmap(0.35 + 0.65 * c / confidences[a].max()), linewidth=1.0,
                    zorder=2 + c)
    off = ~index.drivable(trajectories)  # (N, K, T) in one exact batch query
    ax.scatter(trajectories[off][:, 0], trajectories[off][:, 1], marker="x", s=8, color="red", linewidths=0.8,
               zorder=4, label=f"not drivable ({off.sum()} waypoints)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--map", required=True)
    parser.add_argument("--tracks", help="tracks to predict from and draw the history of")
    parser.add_argument("--frame", type=int, help="the file's frame number to predict at")
    parser.add_argument("--model", default=None, help="a model file, or cv (default: the bundled model)")
    parser.add_argument("--pred", help="an .npz of trajectories and confidences, instead of predicting")
    parser.add_argument("--agent", help="centre the view on this agent (a track id; with --tracks)")
    parser.add_argument("--view", type=float, default=100.0, help="metres across, with --agent (default 100)")
    parser.add_argument("--out", default="predictions.png")
    args = parser.parse_args()

    m = catf.load_map(args.map)
    index = catf.GridIndex.build(m)
    tracks = catf.read_tracks(args.tracks) if args.tracks else None
    if args.pred:
        data = np.load(args.pred)
        trajectories, confidences, agent_ids = data["trajectories"], data["confidences"], []
    else:
        if tracks is None or args.frame is None:
            parser.error("give --tracks and --frame to predict, or --pred NPZ")
        trajectories, confidences, agent_ids = predict(args, m, tracks)

    fig, ax = plt.subplots(figsize=(8, 8), dpi=100)
    draw_map(ax, m)
    if tracks is not None and agent_ids:
        draw_history(ax, tracks, agent_ids, args.frame)
    draw_predictions(ax, index, trajectories, confidences)
    r = catf.offroad_rate(index, trajectories, confidences, k=3)
    ax.set_title(f"{len(trajectories)} agents, r_o,3 = {r['offroad_rate']:.4f}")
    min_x, min_y, max_x, max_y = m.extent
    if args.agent is not None and args.agent in agent_ids:
        cx, cy = trajectories[agent_ids.index(args.agent), :, 0].mean(axis=0)
        min_x, max_x, min_y, max_y = cx - args.view / 2, cx + args.view / 2, cy - args.view / 2, cy + args.view / 2
    ax.set_xlim(min_x, max_x)
    ax.set_ylim(min_y, max_y)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"wrote {args.out}: {len(trajectories)} agents, r_o,3 {r['offroad_rate']:.4f}")


if __name__ == "__main__":
    main()
