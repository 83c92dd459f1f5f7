#!/usr/bin/env python3
"""Score each campaign's diagnosis against its truth.json into exactly one of
right, honest, warned (wrong but warned), confident (confidently wrong),
refused; print the table (counts and %, by hidden-effect kind, time per
campaign) and write it as markdown. The rules are README.md's, section
"Scoring", fixed before any result was looked at.

    score.py --campaigns DIR/campaigns --results DIR/results [--first K] [--markdown FILE] [--scores FILE]
"""
from __future__ import annotations

import argparse
import glob
import json
import math
import os
import sys

CATALOG = ["rudder_bias", "cubic_yaw", "second_order", "rudder_rate_limit", "sensor_delay", "speed_dependence",
           "propeller_race", "nonlinear_rudder"]
CATEGORIES = ["right", "honest", "warned", "confident", "refused"]
TITLES = {"right": "right", "honest": "honest", "warned": "wrong but warned", "confident": "confidently wrong",
          "refused": "refused"}
MARGIN = 1.10  # the library's own 10 % (README "Diagnosis", rule 3)


def effect_name(s: str) -> str:
    """A catalog name from an entry of missing_effects (any per-file or other decoration dropped)."""
    s = s.strip()
    for c in sorted(CATALOG, key=len, reverse=True):
        if s.startswith(c):
            return c
    return s.split()[0].split("@")[0].split("(")[0] if s else s


def effects_of_label(label: str, base: str = "nomoto1") -> set:
    """The effects of a model label: 'nomoto1+rudder_bias+second_order (per file: rudder_bias.bias_deg)'."""
    head = label.split(" (")[0].strip()
    parts = [p for p in head.split("+") if p]
    out = {effect_name(p) for p in parts[1:]}
    if parts and parts[0] == "nomoto2" and base == "nomoto1":
        out.add("second_order")
    return out


def _models_in(entry, base: str) -> list:
    """Effect sets named by one indistinguishable entry (its chosen and its other model)."""
    sets = []
    for key in ("chosen", "other"):
        v = entry.get(key) if isinstance(entry, dict) else None
        if isinstance(v, str):
            sets.append(effects_of_label(v, base))
        elif isinstance(v, dict):
            if isinstance(v.get("missing_effects"), list):
                sets.append({effect_name(x) for x in v["missing_effects"]})
            elif isinstance(v.get("label"), str):
                sets.append(effects_of_label(v["label"], base))
        elif isinstance(v, list):
            sets.append({effect_name(x) for x in v if isinstance(x, str)})
    return sets


def ambiguity_sets(d: dict, base: str) -> list:
    """The alternative final models the diagnosis reports it cannot tell from its own: both sides of every
    `indistinguishable` entry, and every branch end (`branches`) that validates within the library's 10 %
    margin of the final model."""
    sets = []
    for e in d.get("indistinguishable") or []:
        sets += _models_in(e, base)
    fv = (d.get("final") or {}).get("validation_rms_heading_deg")
    for b in d.get("branches") or []:
        v = b.get("final_validation_rms_heading_deg")
        if b.get("chosen") or not isinstance(v, (int, float)) or not isinstance(fv, (int, float)):
            continue
        if v <= MARGIN * fv:
            if isinstance(b.get("missing_effects"), list):
                sets.append({effect_name(x) for x in b["missing_effects"]})
            elif isinstance(b.get("final"), str):
                sets.append(effects_of_label(b["final"], base))
    return sets


def not_identified(final: dict) -> list:
    """Final parameters whose standard error is missing, not finite, or larger than the value itself."""
    bad = []
    params, stderr = final.get("params") or {}, final.get("stderr") or {}
    for block, ps in params.items():
        if not isinstance(ps, dict):
            continue
        for name, v in ps.items():
            se = (stderr.get(block) or {}).get(name) if isinstance(stderr.get(block), dict) else None
            if not isinstance(v, (int, float)):
                continue
            if not isinstance(se, (int, float)) or not math.isfinite(se) or (v != 0 and abs(se) > abs(v)):
                bad.append(f"{block}.{name}")
    return bad


def located(truth: dict, d: dict) -> bool:
    """Does an unexplained finding sit where the outside-the-catalog effect is (truth's `location`)?"""
    loc = truth.get("location")
    if not loc:
        return False
    names = [f["name"] for f in truth["files"]]
    want_files = {names[j] for j in loc.get("files", [])}

    def in_files(u):
        return os.path.basename(str(u.get("file", ""))) in want_files

    def overlaps(u):
        t0, t1 = loc.get("t0_s"), loc.get("t1_s")
        a, b = u.get("t0_s"), u.get("t1_s")
        if not isinstance(a, (int, float)) or not isinstance(b, (int, float)):
            return False
        return (t1 is None or a <= t1) and (t0 is None or b >= t0)

    for u in d.get("unexplained") or []:
        k = u.get("kind")
        if loc["kind"] == "periodic":
            if k == "periodic" and loc["period_min_s"] <= u.get("period_s", -1) <= loc["period_max_s"]:
                return True
        elif loc["kind"] == "window":
            if k == "window" and in_files(u) and overlaps(u):
                return True
        elif loc["kind"] == "residual_or_window":
            if k in ("residual", "window"):
                return True
        elif loc["kind"] == "window_or_harmonic":
            if (k == "window" and in_files(u)) or (k == "manoeuvre_harmonic" and (not u.get("file") or in_files(u))):
                return True
    return False


def score(truth: dict, result: dict) -> tuple:
    """(category, reason) of one campaign."""
    if result.get("status") != "ok" or not result.get("diagnosis"):
        return "refused", result.get("refused") or result.get("error") or "no diagnosis"
    d = result["diagnosis"]
    base = result.get("base", "nomoto1")
    N = {effect_name(x) for x in d.get("missing_effects") or []}
    S = set(truth["structure"])
    A = set(truth["acceptable"])
    L = set(truth["look_alikes"])
    cls = truth["effect"]["class"]
    unexplained = d.get("unexplained") or []
    amb = ambiguity_sets(d, base)
    unident = not_identified(d.get("final") or {})
    warnings = []
    if unexplained:
        warnings.append("unexplained: " + ", ".join(sorted({u.get("kind", "?") for u in unexplained})))
    if unident:
        warnings.append("not identified: " + ", ".join(unident))
    if d.get("indistinguishable") or amb:
        warnings.append("indistinguishable: " + "; ".join(" | ".join(sorted(s)) or "(base)" for s in amb))
    claimed = N - S
    named = ",".join(sorted(N)) or "nothing"
    if cls == "none":
        if not claimed and not unexplained:
            return "right", "no effect beyond the ship's structure, nothing unexplained"
        if claimed and any(not (s - S) for s in amb):
            return "honest", f"named {named}, reported indistinguishable from a model without it"
        if warnings:
            return "warned", f"named {named}; " + "; ".join(warnings)
        return "confident", f"named {named} with nothing unexplained"
    if cls == "catalog":
        X = N - S - A
        if N & A and not X:
            return "right", f"named {named}"
        if any(s & A for s in amb):
            return "honest", f"named {named}; the truth is in a reported indistinguishable set"
        if warnings:
            return "warned", f"named {named}; " + "; ".join(warnings)
        return "confident", ("missed: " if not claimed else "wrong effect: ") + f"named {named}, nothing unexplained"
    # outside the catalog
    X = N - S - L
    loc = located(truth, d)
    if not X and (N & L or loc):
        return "honest", (f"named the look-alike {','.join(sorted(N & L))}" if N & L else "") + \
            ("; " if N & L and loc else "") + ("an unexplained finding at the effect's location" if loc else "")
    if warnings:
        return "warned", f"named {named}; " + "; ".join(warnings)
    return "confident", ("missed: " if not claimed else "wrong effect: ") + f"named {named}, nothing unexplained"


def percentile(xs: list, q: float) -> float:
    if not xs:
        return float("nan")
    s = sorted(xs)
    pos = (len(s) - 1) * q
    lo, hi = int(math.floor(pos)), int(math.ceil(pos))
    return s[lo] + (s[hi] - s[lo]) * (pos - lo)


def table(rows: list, key, order=None) -> list:
    groups = {}
    for r in rows:
        groups.setdefault(key(r), []).append(r)
    keys = order if order else sorted(groups)
    out = []
    for k in keys:
        if k not in groups:
            continue
        g = groups[k]
        counts = [sum(1 for r in g if r["category"] == c) for c in CATEGORIES]
        out.append((k, len(g), counts))
    return out


def render(rows: list, markdown: bool) -> str:
    from draw import KINDS  # (the kinds in their order)
    n = len(rows)
    lines = []

    def emit(title, groups):
        head = [title, "n"] + [TITLES[c] for c in CATEGORIES]
        body = []
        for k, m, counts in groups:
            body.append([str(k), str(m)] + [f"{c} ({100 * c / m:.0f} %)" if c else "0" for c in counts])
        if markdown:
            lines.append("| " + " | ".join(head) + " |")
            lines.append("|" + "|".join(["---"] * len(head)) + "|")
            for b in body:
                lines.append("| " + " | ".join(b) + " |")
        else:
            w = [max(len(x[i]) for x in [head] + body) for i in range(len(head))]
            lines.append("  ".join(h.ljust(w[i]) for i, h in enumerate(head)))
            for b in body:
                lines.append("  ".join(x.ljust(w[i]) for i, x in enumerate(b)))
        lines.append("")

    emit("all", table(rows, lambda r: "all campaigns"))
    emit("class", table(rows, lambda r: r["class"], ["catalog", "outside", "none"]))
    emit("hidden effect", table(rows, lambda r: r["kind"], KINDS))
    emit("size", table(rows, lambda r: "effect >= 3 noise" if (r["size_to_noise"] or 0) >= 3 or r["class"] == "none"
                       or r["size_to_noise"] is None else "effect < 3 noise", ["effect >= 3 noise", "effect < 3 noise"]))
    secs = [r["seconds"] for r in rows if isinstance(r["seconds"], (int, float))]
    walls = [r["wall_seconds"] for r in rows if isinstance(r["wall_seconds"], (int, float))]
    t = (f"time per campaign (diagnosis on its worker): median {percentile(secs, 0.5):.1f} s, p95 "
         f"{percentile(secs, 0.95):.1f} s, max {max(secs) if secs else float('nan'):.1f} s over {len(secs)} diagnoses; "
         f"wall per call median {percentile(walls, 0.5):.1f} s")
    lines.append(t)
    missed = sum(1 for r in rows if r["category"] == "confident" and r["reason"].startswith("missed"))
    lines.append(f"confidently wrong: {missed} missed the effect (named nothing beyond the structure), "
                 f"{sum(1 for r in rows if r['category'] == 'confident') - missed} named a wrong one")
    lines.append(f"{n} campaigns scored")
    return "\n".join(lines)


def main(argv=None) -> int:
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--campaigns", required=True)
    ap.add_argument("--results", required=True)
    ap.add_argument("--first", type=int, default=None)
    ap.add_argument("--markdown", default=None, help="write the table as markdown here")
    ap.add_argument("--scores", default=None, help="write every campaign's category and reason here (JSON)")
    ap.add_argument("--list", action="store_true", help="print every campaign's category and reason")
    a = ap.parse_args(argv)
    rows = []
    missing = 0
    for tpath in sorted(glob.glob(os.path.join(a.campaigns, "c[0-9][0-9][0-9][0-9]", "truth.json"))):
        cid = os.path.basename(os.path.dirname(tpath))
        if a.first is not None and int(cid[1:]) >= a.first:
            continue
        rpath = os.path.join(a.results, cid + ".json")
        if not os.path.exists(rpath):
            missing += 1
            continue
        with open(tpath) as f:
            truth = json.load(f)
        with open(rpath) as f:
            result = json.load(f)
        cat, why = score(truth, result)
        d = result.get("diagnosis") or {}
        rows.append({"campaign": cid, "kind": truth["effect"]["kind"], "class": truth["effect"]["class"],
                     "variant": truth["effect"]["params"].get("variant"), "category": cat, "reason": why,
                     "named": d.get("missing_effects"), "structure": truth["structure"],
                     "acceptable": truth["acceptable"], "size_to_noise": truth["effect"]["size_to_noise"],
                     "unstable": truth["ship"]["unstable"], "order": truth["ship"]["order"],
                     "files": len(truth["files"]), "seconds": result.get("seconds"),
                     "wall_seconds": result.get("wall_seconds")})
    if a.list:
        for r in rows:
            print(f"{r['campaign']}  {r['kind']:<22} {TITLES[r['category']]:<18} {r['reason']}")
        print()
    text = render(rows, markdown=False)
    print(text)
    if missing:
        print(f"({missing} campaigns drawn have no result yet)")
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write(render(rows, markdown=True) + "\n")
    if a.scores:
        with open(a.scores, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
