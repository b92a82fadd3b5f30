"""``rvfault describe DIR``: classes, conditions, channels, resolution, physics and size."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("describe", help="what a dataset holds: classes x severities x "
                       "conditions, channels, what a record resolves, lift-off, size")
    p.add_argument("dataset", metavar="DIR", help="dataset directory (from rvfault generate)")
    p.add_argument("--verify", action="store_true",
                   help="hash every shard, also those describe does not read (those it reads "
                        "are hashed always, as rvfault.load does)")
    p.add_argument("--no-scan", action="store_true",
                   help="do not read the keyphase records (read by default up to 512 MiB of "
                        "signals)")
    p.add_argument("--write-card", action="store_true",
                   help="also rewrite DIR/README.md from this summary (adds the contact "
                        "statistics and, after rvfault features, a features config)")
    p.add_argument("--overwrite", action="store_true",
                   help="with --write-card: replace a README.md that is not rvfault's own "
                        "card (edited since, or someone else's; default: refuse it)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    from rvfault.commands._output import emit
    from rvfault.errors import ParameterError

    if args.overwrite and not args.write_card:
        raise ParameterError("--overwrite", "applies to --write-card only",
                             "add --write-card, or leave --overwrite out")
    from rvfault.datasets.describe import describe, format_description, write_card

    if args.verify:
        from rvfault.datasets.integrity import verify

        verify(args.dataset)
    s = describe(args.dataset, scan_keyphase=False if args.no_scan else None)
    text = format_description(s)
    extra = _features_text(args.dataset, s)
    if extra:
        text += "\n\n" + extra
    if args.write_card:
        s["card"] = str(write_card(args.dataset, s, overwrite=args.overwrite))
        text += f"\n\ncard written: {s['card']}"
    emit(args, s, text)
    return 0


def _features_text(path, summary: dict) -> str:
    """What the feature sets read (issue 22): each featurized channel with its bandwidth, the
    channels of each set, and per class which shaft periods a record resolves; added to the
    summary as ``features_assume`` and rendered as the card renders it
    (:func:`rvfault.datasets.hub.features_markdown`)."""
    import json
    from pathlib import Path

    from rvfault.datasets.hub import features_markdown
    from rvfault.features.channels import channel_summary
    from rvfault.features.synchronous import class_periods
    from rvfault.features.table import dataset_reducer, table_record

    try:
        man = json.loads((Path(path) / "manifest.json").read_text(encoding="utf-8"))
        _, design = dataset_reducer(man)
    except Exception:                      # describe has already reported a bad manifest
        return ""
    rec = table_record(Path(path) / "features.parquet") or {}
    cs = channel_summary(man, rec.get("channels"), rec.get("sets"))
    try:
        from rvfault.datasets.scenario import parse_scenario

        scen = parse_scenario(man["scenario_text"])
        per = class_periods(design.geometry, list(dict.fromkeys(f.label for f in scen.faults)),
                            scen.speeds_rpm, scen.duration)
    except Exception:                      # no scenario text, or one this rvfault cannot read
        per = {}
    summary["features_assume"] = {**cs, "class_periods": per,
                                  "tsa_scopes": rec.get("tsa_scopes"),
                                  "computed": bool(rec)}
    return "\n".join(features_markdown(summary["features_assume"]))
