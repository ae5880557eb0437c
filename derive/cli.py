"""``groundres derive [--check] [--blades N]``: regenerate ``generated/`` or check it.

Registered with the runtime's command line through the entry point group
``groundres.commands``, so that the runtime never imports the derivation.
"""

import sys


def register(subparsers):
    """Add the ``derive`` command to the CLI's subparsers."""
    parser = subparsers.add_parser(
        "derive",
        help="re-derive the model with SymPy and regenerate generated/",
        description="Re-derive the equations from the energies and write generated/ "
        "(CasADi functions, C source, manifest).",
    )
    parser.add_argument("--check", action="store_true", help="only check that generated/ is up to date; exit 1 if stale")
    parser.add_argument("--blades", type=int, default=None, help="number of blades N >= 3 (default: as in the manifest, else 4)")
    parser.set_defaults(run=run)


def run(args):
    from . import emit

    if args.check:
        problems = emit.check()
        for problem in problems:
            print(f"stale: {problem}", file=sys.stderr)
        if not problems:
            print("generated/ is up to date")
        return 1 if problems else 0
    settings = {}
    if args.blades is not None:
        if args.blades < 3:
            print(f"error: --blades must be an integer >= 3, got {args.blades}", file=sys.stderr)
            return 2
        settings["blades"] = args.blades
    else:
        settings["blades"] = emit.current_settings().get("blades", emit.DEFAULT_SETTINGS["blades"])
    manifest = emit.emit(settings=settings)
    print(f"wrote {len(manifest['functions'])} functions to {emit.GENERATED_DIR} (source hash {manifest['source_hash'][:12]})")
    return 0
