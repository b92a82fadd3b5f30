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
    if args.write_card:
        s["card"] = str(write_card(args.dataset, s, overwrite=args.overwrite))
        text += f"\n\ncard written: {s['card']}"
    emit(args, s, text)
    return 0
