"""arm-bag: inspect, export and recover bags without ROS.

    arm-bag info run1                       # what `ros2 bag info run1` prints
    arm-bag info run1 --json
    arm-bag export run1 --topic /joint_states --fields position,velocity[0] --output q.csv
    arm-bag recover run1                    # after the recorder was killed (SIGKILL, power cut)
    arm-bag types run1                      # build the types run1 uses that are not installed

Exit codes: 0 done, 1 the bag could not be read or written (the message says which file), 2 bad
arguments.
"""
import argparse
import json
import os
import sys

from arm_control.bag.metadata import BagError

EXAMPLES = __doc__.split("\n\n")[1]


def _parser():
    p = argparse.ArgumentParser(prog="arm-bag", description="Inspect, export and recover MCAP bags "
                                "(rosbag2 Jazzy layout).", epilog="examples:\n" + EXAMPLES,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True, metavar="{info,export,recover,types}")
    info = sub.add_parser("info", help="topics, types, counts, duration, size, compression")
    info.add_argument("bag", help="bag directory or .mcap file")
    info.add_argument("--json", action="store_true", help="print a JSON object instead of text")
    export = sub.add_parser("export", help="fields of one topic to CSV, one row per message")
    export.add_argument("bag", help="bag directory or .mcap file")
    export.add_argument("--topic", required=True, help="topic to export, e.g. /joint_states")
    export.add_argument("--fields", required=True,
                        help="comma-separated field paths, e.g. position,header.stamp.sec,velocity[0]")
    export.add_argument("--output", required=True, help="CSV file to write (must not exist)")
    export.add_argument("--json", action="store_true", help="print the result as JSON")
    recover = sub.add_parser("recover", help="make a killed recorder's bag readable again")
    recover.add_argument("bag", help="bag directory")
    recover.add_argument("--json", action="store_true", help="print the result as JSON")
    types = sub.add_parser("types", help="build the message types the bag uses but the install lacks, "
                           "from the definitions in the bag (bag_player then plays them)")
    types.add_argument("bag", help="bag directory or .mcap file")
    types.add_argument("--prefix", help="where to install them (default $ARM_BAG_TYPES or "
                       "~/.cache/arm_suite/bag_types: where bag_player looks)")
    return p


def _types(args):
    from arm_control.bag.definitions import type_hash
    from arm_control.bag.reader import BagReader
    from arm_control.bag.type_build import build_types, default_prefix, type_installed, use_prefix
    prefix = os.path.abspath(args.prefix or default_prefix())
    with BagReader(args.bag) as reader:
        channels = list(reader.channels.values())
    use_prefix(prefix)              # what was built there before counts as installed
    if all(type_installed(c.type) for c in channels):
        print(f"{args.bag}: every message type is installed (or built before into {prefix}); "
              "nothing to build")
        return
    built, refused = build_types(channels, prefix)
    use_prefix(prefix)              # the new packages' definitions, for their type hashes
    recorded = {c.type: c.type_description_hash for c in channels}
    for package, names in sorted(built.items()):
        for name in names:
            ours, theirs = type_hash(name), recorded.get(name, "")
            check = ("its type hash is the recorded one" if ours and ours == theirs else
                     "no hash recorded to compare" if not theirs else
                     f"TYPE HASH DIFFERS from the recorded one ({ours} != {theirs})")
            print(f"built {name} ({package}): {check}")
    for name, reason in sorted(refused.items()):
        print(f"cannot build {name} from the bag: {reason}")
    if built:
        where = "" if prefix == os.path.abspath(default_prefix()) else f" -p type_prefix:={prefix}"
        print(f"installed into {prefix}; play with: bag_player -p bag:={args.bag}{where}")
    if refused:
        raise ValueError(f"{len(refused)} type(s) of {args.bag} cannot be built from its definitions")


def _info(args):
    from arm_control.bag.info import bag_info, format_info
    info = bag_info(args.bag)
    print(json.dumps(info, indent=2) if args.json else format_info(info))


def _export(args):
    from arm_control.bag.info import export_csv
    if os.path.exists(args.output):
        raise BagError(f"{args.output}: output file already exists (nothing was overwritten)")
    fields = [f.strip() for f in args.fields.split(",") if f.strip()]
    try:
        rows = export_csv(args.bag, args.topic, fields, args.output)
    except BaseException:
        if os.path.exists(args.output):
            os.remove(args.output)        # no half-written CSV left behind
        raise
    result = {"output": args.output, "topic": args.topic, "rows": rows}
    print(json.dumps(result) if args.json else f"wrote {rows} rows of {args.topic} to {args.output}")


def _recover(args):
    from arm_control.bag.recover import recover
    results, backup = recover(args.bag)
    if args.json:
        print(json.dumps({"files": [{"file": r.path, "repaired": r.repaired, "messages_kept": r.messages_kept,
                                     "bytes_dropped": r.bytes_dropped} for r in results],
                          "metadata_rewritten": backup is not None, "metadata_backup": backup or None},
                         indent=2))
        return
    if backup is None:
        print(f"{args.bag}: complete bag ({sum(r.messages_kept for r in results)} messages in "
              f"{len(results)} file(s)); nothing needs recovery, nothing was changed")
        return
    for r in results:
        if r.repaired:
            print(f"{r.path}: recovered {r.messages_kept} messages; dropped an incomplete tail of "
                  f"{r.bytes_dropped} bytes (the original is kept as {r.path}.damaged)")
        else:
            print(f"{r.path}: complete, {r.messages_kept} messages, left as it is")
    saved = f" (the old one kept as {backup})" if backup else ""
    print(f"kept {sum(r.messages_kept for r in results)} messages in total; metadata.yaml rebuilt{saved}")


def main(argv=None):
    args = _parser().parse_args(sys.argv[1:] if argv is None else argv)
    try:
        {"info": _info, "export": _export, "recover": _recover, "types": _types}[args.command](args)
    except (BagError, LookupError, OSError, RuntimeError, ValueError) as e:
        print(f"arm-bag {args.command}: error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
