"""The outputs of neckgym.training.evaluate: evaluation.json, report.md and the PNG plots."""

from __future__ import annotations

import json
import math
import statistics
import re
from pathlib import Path
from typing import Any, Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import neckgym  # noqa: E402
from neckgym import _core  # noqa: E402
from neckgym.formatting import channel_label, fmt  # noqa: E402

from .episodes import Episode  # noqa: E402

POLICY = "policy"  # the learned policy's key among the controllers
CEILING = "each run's best grid setting"  # the in-sample ceiling column of the per-severity table

# the ISO/TS 18571 rated channels: a sled-test record's head channels
CHANNELS = tuple(_core.HEAD_CHANNELS)
# lower bound of each grade, best first (the scale a published FE neck study used with CORA)
GRADES = ((0.86, "excellent"), (0.65, "good"), (0.44, "fair"), (0.26, "marginal"))
PLOT_DPI = 100
PNG_COLOURS = 256  # palette size of the saved plots (keeps them small)


def grade(r: Optional[float]) -> str:
    """The verbal grade (GRADES) of an ISO/TS 18571 rating."""
    if r is None:
        return "n/a"
    return next((name for bound, name in GRADES if r >= bound), "unacceptable")


def figure_scenarios(scenarios: Sequence[str], most: Optional[int]) -> list[str]:
    """The scenarios given per-scenario figures: all (None), else `most` of them spread evenly
    over the list, the first and the last among them (each figure takes about 2 s to draw)."""
    if most is None or most >= len(scenarios):
        return list(scenarios)
    if most <= 0:
        return []
    if most == 1:
        return [scenarios[0]]
    return [scenarios[round(i * (len(scenarios) - 1) / (most - 1))] for i in range(most)]


def write_outputs(out: Path, evaluation: dict[str, Any], episodes: dict[str, dict[str, Episode]], env_kwargs: dict[str, Any],
                  figures_for: Optional[int] = None) -> None:
    """evaluation.json, the PNGs (per-scenario ones for `figure_scenarios(..., figures_for)`) and
    report.md in `out`."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "evaluation.json").write_text(json.dumps(evaluation, indent=1) + "\n")
    slugs = scenario_slugs(list(episodes))
    groups = muscle_groups(env_kwargs)
    figures: dict[str, list[tuple[str, str]]] = {s: [] for s in episodes}
    for scenario in figure_scenarios(list(episodes), figures_for):
        figures[scenario] = write_figures(out, slugs[scenario], scenario, episodes[scenario],
                                          evaluation["best_fixed"][scenario], groups)
    points = effort_points(evaluation)
    if any(name != POLICY for name in points):  # a front needs a fixed controller
        evaluation["effort_front"] = {"points": points, "front": rating_front(points)}
        plot_effort(out / EFFORT_FIGURE, points)
        (out / "evaluation.json").write_text(json.dumps(evaluation, indent=1) + "\n")
    modulation = severity_modulation(episodes, groups)
    if modulation:
        evaluation["modulation"] = modulation
        plot_modulation(out / "modulation.png", episodes, groups)
        (out / "evaluation.json").write_text(json.dumps(evaluation, indent=1) + "\n")
    (out / "report.md").write_text(report_markdown(evaluation, figures))


EFFORT_FIGURE = "rating_effort.png"


def effort_points(evaluation: dict[str, Any]) -> dict[str, list[float]]:
    """Each controller's mean (effort: mean u², ISO/TS 18571 R) over the scenarios every
    controller was rated on; empty if none was."""
    rated = [s for s, by in evaluation["scenarios"].items() if all(r.get("overall") is not None for r in by.values())]
    if not rated:
        return {}
    controllers = evaluation["scenarios"][rated[0]]
    return {c: [statistics.fmean(evaluation["scenarios"][s][c]["effort"] for s in rated),
                statistics.fmean(evaluation["scenarios"][s][c]["overall"] for s in rated)] for c in controllers}


def rating_front(points: dict[str, Sequence[float]]) -> list[str]:
    """The fixed controllers no other fixed one beats on both effort and R, by effort."""
    best, kept = -float("inf"), []
    for name, (_, rating) in sorted(((n, p) for n, p in points.items() if n != POLICY), key=lambda kv: (kv[1][0], -kv[1][1])):
        if rating > best:
            best, kept = rating, kept + [name]
    return kept


def plot_effort(path: Path, points: dict[str, Sequence[float]]) -> None:
    """R against effort: every fixed controller, the front of the fixed ones, and the policy."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    fixed = {n: p for n, p in points.items() if n != POLICY}
    ax.scatter(*zip(*fixed.values()), s=14, color="tab:blue", alpha=0.5, label="fixed recipes and passive")
    edge = [fixed[n] for n in rating_front(points)]
    ax.step([e for e, _ in edge] + [1.0], [r for _, r in edge] + [edge[-1][1]], where="post", color="tab:blue",
            lw=1.2, label="their front")
    if POLICY in points:
        ax.plot(*points[POLICY], "*", ms=13, color="tab:red", label="policy")
    ax.set(xlabel="effort: mean u² over muscles and time", ylabel="ISO/TS 18571 R (higher is better)",
           title="rating against effort, mean over the rated scenarios", xlim=(0, 1))
    ax.legend(fontsize=8)
    save_png(fig, path)


def effort_lines(evaluation: dict[str, Any]) -> list[str]:
    """The report's rating-against-effort section: the figure and the front, with the policy."""
    front = evaluation.get("effort_front")
    if not front:
        return []
    points = front["points"]
    rows = [[n, f"{points[n][0]:.3f}", fmt(points[n][1])]
            for n in ([POLICY] if POLICY in points else []) + front["front"]]
    return ["", "## Rating against effort", "",
            "Each controller's mean effort (mean u² over muscles and 1 ms samples) and mean R over the rated "
            "scenarios; the fixed controllers on the front are those no other fixed one beats on both.", "",
            *markdown_table(["controller", "effort", "R"], rows), "", f"![R against effort]({EFFORT_FIGURE})"]


def scenario_slugs(scenarios: list[str]) -> dict[str, str]:
    """A distinct file-name stem per scenario (a CSV path gives its file stem)."""
    slugs: dict[str, str] = {}
    for s in scenarios:
        stem = Path(s).stem if s.lower().endswith(".csv") else s
        slug = re.sub(r"[^A-Za-z0-9._-]+", "_", stem)
        while slug in slugs.values():
            slug += "_"
        slugs[s] = slug
    return slugs


def muscle_groups(env_kwargs: dict[str, Any]) -> tuple[list[str], list[int]]:
    """The functional muscle groups ("splenius_L", ...) and each muscle's group index."""
    core = neckgym.NeckEnv(**{**env_kwargs, "action_groups": "groups"}).core
    return list(core.action_names), list(core.muscle_action_index)


def write_figures(
    out: Path, slug: str, scenario: str, by: dict[str, Episode], best: dict[str, Any], groups: tuple[list[str], list[int]]
) -> list[tuple[str, str]]:
    """The scenario's PNGs; returns (caption, file name) of each."""
    # without a rating (no reference) the first active recipe stands in for the best
    fixed = best["controller"] or next((c for c in by if c not in (POLICY, "passive")), None)
    shown = list(dict.fromkeys(c for c in (POLICY, fixed, "passive") if c in by))
    figures = [(f"rated channels: {', '.join(shown)}", f"{slug}_channels.png")]
    plot_channels(out / figures[0][1], scenario, {c: by[c] for c in shown})
    if POLICY in by:
        figures.append(("policy: excitation and activation per functional muscle group", f"{slug}_muscles.png"))
        plot_muscle_groups(out / figures[1][1], scenario, by[POLICY], groups)
    return figures


def save_png(fig: Any, path: Path) -> None:
    """Save a figure as a small palette PNG (PLOT_DPI, PNG_COLOURS colours) and close it."""
    from PIL import Image

    fig.tight_layout()
    fig.set_dpi(PLOT_DPI)
    fig.canvas.draw()
    image = Image.fromarray(np.asarray(fig.canvas.buffer_rgba())[..., :3])
    image.quantize(colors=PNG_COLOURS, method=Image.Quantize.MEDIANCUT).save(path, optimize=True)
    plt.close(fig)


def controller_style(name: str, rank: int) -> dict[str, Any]:
    """Line style of a controller in the channel plot: passive grey, the policy and best fixed in colour."""
    if name == "passive":
        return {"color": "0.55", "lw": 1.2, "label": "passive"}
    colour = "tab:red" if name == POLICY else ("tab:blue", "tab:green")[rank % 2]
    return {"color": colour, "lw": 1.6, "label": name}


def plot_channels(path: Path, scenario: str, episodes: dict[str, Episode]) -> None:
    """The six rated channels of each episode over time, against the reference ± SD band (shaded)."""
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5), sharex=True)
    reference = {c: (v, sd) for c, v, sd in next(iter(episodes.values())).reference}
    for ax, channel in zip(axes.flat, CHANNELS):
        if channel in reference:
            values, sd = reference[channel]
            t_ref = next(iter(episodes.values())).responses["time_ms"][: len(values)]
            values, sd = values[: len(t_ref)], sd[: len(t_ref)]
            ax.fill_between(t_ref, values - sd, values + sd, color="0.85", label="reference ± SD")
            ax.plot(t_ref, values, color="k", lw=1.0, ls="--", label="reference")
        for rank, (name, episode) in enumerate(episodes.items()):
            ax.plot(episode.responses["time_ms"], episode.responses[channel], **controller_style(name, rank))
        ax.set_ylabel(channel_label(channel))
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time (ms)")
    axes.flat[0].legend(fontsize=8)
    fig.suptitle(scenario)
    save_png(fig, path)


def group_means(values: np.ndarray, muscle_group: list[int], n_groups: int) -> np.ndarray:
    """Mean over each group's muscles of per-muscle values (time, muscles) -> (time, groups)."""
    index = np.asarray(muscle_group)
    return np.stack([values[:, index == g].mean(axis=1) for g in range(n_groups)], axis=1)


def group_bases(names: list[str]) -> list[str]:
    """The functional groups without their side ("splenius_L" -> "splenius"), in order."""
    return list(dict.fromkeys(re.sub(r"_[LR]$", "", n) for n in names))


def group_grid(bases: list[str]) -> tuple[Any, Any]:
    """A figure with one panel per functional group, two rows."""
    cols = (len(bases) + 1) // 2
    return plt.subplots(2, cols, figsize=(2.8 * cols, 5.5), sharex=True, sharey=True, squeeze=False)


def finish_group_grid(fig: Any, axes: Any, bases: list[str], ylabel: str, title: str, path: Path) -> None:
    """Titles, limits and labels of a group_grid figure; saved to `path`."""
    for ax, base in zip(axes.flat, bases):
        ax.set_title(base.replace("_", " "), fontsize=9)
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(bases):]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel(ylabel)
    for ax in axes[-1]:
        ax.set_xlabel("time (ms)")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(title)
    save_png(fig, path)


def plot_muscle_groups(path: Path, scenario: str, episode: Episode, groups: tuple[list[str], list[int]]) -> None:
    """Excitation u and activation A (from the responses) per functional group and side."""
    names, muscle_group = groups

    def per_group(state: str) -> np.ndarray:
        values = np.stack([episode.responses[f"muscle_{m}_{state}"] for m in episode.muscle_names], axis=1)
        return group_means(values, muscle_group, len(names))

    t = episode.responses["time_ms"]
    u, a = per_group("excitation"), per_group("activation")
    bases = group_bases(names)
    fig, axes = group_grid(bases)
    for ax, base in zip(axes.flat, bases):
        for side, colour, dashes in (("R", "tab:blue", (None, None)), ("L", "tab:orange", (4, 3))):
            if f"{base}_{side}" not in names:
                continue
            g = names.index(f"{base}_{side}")
            ax.step(t, u[:, g], where="pre", color=colour, lw=0.8, alpha=0.7, label=f"u {side}")
            ax.plot(t, a[:, g], color=colour, lw=1.8, dashes=dashes, label=f"A {side}")
    finish_group_grid(fig, axes, bases, "excitation u, activation A (0-1)",
                      f"{scenario}: policy, group means (u thin, A thick; R blue solid, L orange dashed)", path)


def severity_episodes(episodes: dict[str, dict[str, Episode]]) -> dict[str, Episode]:
    """The policy's episode on one scenario per NBDL severity: the mean pulse, else the first run."""
    chosen: dict[str, Episode] = {}
    for scenario, by in episodes.items():
        m = re.fullmatch(r"nbdl-(\d+)g-frontal(-\d+)?", scenario)
        if m and POLICY in by and (m[2] is None or f"{m[1]} g" not in chosen):
            chosen[f"{m[1]} g"] = (scenario, by[POLICY])
    return {f"{g} ({s})": e for g, (s, e) in sorted(chosen.items(), key=lambda kv: int(kv[0].split()[0]))}


def pooled_excitation(episode: Episode, groups: tuple[list[str], list[int]]) -> tuple[list[str], np.ndarray]:
    """The functional groups with both sides pooled, and each one's mean excitation u over time."""
    names, muscle_group = groups
    bases = group_bases(names)
    index = [bases.index(re.sub(r"_[LR]$", "", names[g])) for g in muscle_group]
    u = np.stack([episode.responses[f"muscle_{m}_excitation"] for m in episode.muscle_names], axis=1)
    return bases, group_means(u, index, len(bases))


def severity_modulation(episodes: dict[str, dict[str, Episode]], groups: tuple[list[str], list[int]]) -> dict[str, Any]:
    """Per severity and functional group (both sides): the policy's peak excitation u and
    when u first reaches half of it (ms): how the policy sets its activation to the severity."""
    out: dict[str, Any] = {}
    for label, episode in severity_episodes(episodes).items():
        bases, u = pooled_excitation(episode, groups)
        t = episode.responses["time_ms"]
        rows = {}
        for j, base in enumerate(bases):
            peak = float(u[:, j].max())
            rising = np.nonzero(u[:, j] >= 0.5 * peak)[0] if peak > 0 else []
            rows[base] = {"peak_u": peak, "half_peak_ms": float(t[rising[0]]) if len(rising) else None,
                          "mean_u": float(u[:, j].mean())}
        out[label] = rows
    return out


def plot_modulation(path: Path, episodes: dict[str, dict[str, Episode]], groups: tuple[list[str], list[int]]) -> None:
    """The policy's excitation per functional group (both sides), one line per severity."""
    chosen = severity_episodes(episodes)
    bases = group_bases(groups[0])
    fig, axes = group_grid(bases)
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, len(chosen)))
    for (label, episode), colour in zip(chosen.items(), colours):
        _, u = pooled_excitation(episode, groups)
        for j, ax in enumerate(axes.flat[:len(bases)]):
            ax.step(episode.responses["time_ms"], u[:, j], where="pre", color=colour, lw=1.4, label=label.split(" (")[0])
    finish_group_grid(fig, axes, bases, "excitation u (0-1)",
                      "policy's excitation per muscle group (both sides) at each NBDL severity", path)


def severity_lines(evaluation: dict[str, Any]) -> list[str]:
    """The per-severity comparison and the modulation table of the report (none without NBDL runs)."""
    summary = evaluation.get("by_severity") or {}
    if not summary:
        return []
    names = ["best literature recipe R", *evaluation.get("baselines", {})]
    if summary["overall"].get(CEILING) is not None:
        names.append(CEILING)
    header = ["severity", "runs", "policy", "best literature recipe (at this severity)",
              *[f"{n} (in-sample ceiling)" if n == CEILING else n for n in names[1:]]]
    rows = []
    for g, r in summary["severities"].items():
        rows.append([g, str(len(r["runs"])), fmt(r[POLICY]),
                     f"{fmt(r['best literature recipe R'])} (`{r['best literature recipe']}`)",
                     *[fmt(r[n]) for n in names[1:]]])
    o = summary["overall"]
    rows.append(["**overall** (mean over severities)", "", fmt(o[POLICY]), fmt(o["best literature recipe R"]),
                 *[fmt(o[n]) for n in names[1:]]])
    lines = ["", "## Per severity", "",
             "Mean R over each severity's NBDL runs (the mean pulses excluded). Baselines: "
             + "; ".join(f"{n}: `{spec}`" for n, spec in evaluation.get("baselines", {}).items()), "",
             *markdown_table(header, rows)]
    modulation = evaluation.get("modulation") or {}
    if modulation:
        labels = list(modulation)
        groups = list(next(iter(modulation.values())))
        lines += ["", "### How the policy sets its activation to the severity", "",
                  "Peak excitation u of each functional group (both sides), and in brackets when u first "
                  "reaches half its peak (ms). The published finding: lower severities need lower or later activation.", "",
                  *markdown_table(["group", *labels],
                                  [[g, *[f"{modulation[label][g]['peak_u']:.2f} ({fmt(modulation[label][g]['half_peak_ms'], 0)})" for label in labels]]
                                   for g in groups]),
                  "", "![policy excitation per muscle group at each severity](modulation.png)"]
    return lines


def sorted_controllers(results: dict[str, dict[str, Any]]) -> list[str]:
    """Controllers by overall rating, best first; unrated ones last in their given order."""
    return sorted(results, key=lambda c: -results[c]["overall"] if results[c]["overall"] is not None else math.inf)


TABLE_HEADER = (
    ["controller", "R", "grade"]
    + [f"R {c}" for c in CHANNELS]
    + ["head flexion rel. T1 peak (deg)", "head x accel. peak (g)", "HIC15", "Nij",
       "head ang. accel. peak (rad/s²)", "worst ligament (% dyn. failure)"]
)


def table_row(name: str, r: dict[str, Any]) -> list[str]:
    """One controller's row of a scenario table."""
    injury, peaks = r["injury"], r["peaks"]
    worst = injury.get("ligament_worst") or [None, None]
    ligament = "—" if worst[1] is None else f"{worst[1]:.0f} ({worst[0]})"
    label = f"**{name}**" if name == POLICY else f"`{name}`"
    if r["failure"]:
        label += f" (failed: {r['failure']})"
    return (
        [label, fmt(r["overall"]), grade(r["overall"])]
        + [fmt(r["channels"].get(c)) for c in CHANNELS]
        + [fmt(peaks.get("head_rel_t1_y_rot_deg"), 1), fmt(peaks.get("head_x_accel_g"), 1), fmt(injury.get("hic15"), 0),
           fmt(injury.get("nij"), 2), fmt(injury.get("head_angular_accel_peak_rad_s2"), 0), ligament]
    )


def markdown_table(header: list[str], rows: list[list[str]]) -> list[str]:
    """Lines of a markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return lines + ["| " + " | ".join(row) + " |" for row in rows]


def verdict(scenario: str, evaluation: dict[str, Any]) -> str:
    """The sentence on whether the policy beats the best fixed recipe, and by how much."""
    best = evaluation["best_fixed"][scenario]
    policy = evaluation["scenarios"][scenario].get(POLICY)
    if policy is None:
        return f"No policy evaluated; the best fixed recipe is `{best['controller']}` (R = {fmt(best['overall'])})."
    if policy["overall"] is None or best["overall"] is None:
        return "No reference response: no ISO rating, so no winner; compare the injury criteria."
    delta = policy["overall"] - best["overall"]
    beats = "beats" if evaluation["policy_beats_best_fixed"][scenario] else "does not beat"
    margin = f"by {delta:.3f}" if delta > 0 else f"falls {-delta:.3f} short"
    return (f"The policy (R = {fmt(policy['overall'])}) {beats} the best fixed recipe `{best['controller']}` "
            f"(R = {fmt(best['overall'])}): {margin} in R.")


def summary_rows(evaluation: dict[str, Any]) -> list[list[str]]:
    """One row per scenario: the policy's and the best fixed recipe's rating."""
    rows = []
    for scenario, results in evaluation["scenarios"].items():
        best = evaluation["best_fixed"][scenario]
        policy = (results.get(POLICY) or {}).get("overall")
        beats = evaluation["policy_beats_best_fixed"][scenario]
        delta = None if policy is None or best["overall"] is None else policy - best["overall"]
        rows.append([
            f"[{scenario}](#{anchor(scenario)})", fmt(policy), grade(policy) if policy is not None else "—",
            f"`{best['controller']}`" if best["controller"] else "—", fmt(best["overall"]),
            grade(best["overall"]) if best["overall"] is not None else "—",
            "—" if delta is None else f"{delta:+.3f}", "—" if beats is None else ("yes" if beats else "no"),
        ])
    return rows


def anchor(heading: str) -> str:
    """GitHub's anchor of a markdown heading."""
    return re.sub(r"[^a-z0-9 _-]", "", heading.lower()).replace(" ", "-")


def report_markdown(evaluation: dict[str, Any], figures: dict[str, list[tuple[str, str]]]) -> str:
    """The markdown report: a summary table, then per scenario its table, verdict and plots."""
    lines = [
        "# Evaluation: learned policy against the fixed recipes",
        "",
        f"Policy: `{evaluation['policy']}`" if evaluation["policy"] else "Policy: none (fixed recipes only)",
        "",
        "One nominal episode per controller and scenario (seed 0, no onset shift, amplitude jitter or sensor noise). "
        "R is the overall ISO/TS 18571 rating of the six head channels against the reference "
        "(excellent ≥ 0.86, good ≥ 0.65, fair ≥ 0.44, marginal ≥ 0.26, else unacceptable).",
        "",
        "## Summary",
        "",
        *markdown_table(["scenario", "policy R", "grade", "best fixed recipe", "its R", "grade", "policy − best", "policy beats best?"],
                        summary_rows(evaluation)),
        *severity_lines(evaluation),
        *effort_lines(evaluation),
    ]
    for scenario, results in evaluation["scenarios"].items():
        rows = [table_row(c, results[c]) for c in sorted_controllers(results)]
        lines += ["", f"## {scenario}", "", *markdown_table(TABLE_HEADER, rows), "", verdict(scenario, evaluation), ""]
        lines += [f"![{caption}]({name})" for caption, name in figures[scenario]]
    return "\n".join(lines) + "\n"
