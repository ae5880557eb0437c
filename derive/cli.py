"""``groundres derive [--config FILE | --blades N] [--out DIR] [--check]``: derive generated code, or check it.

Without ``--config`` or ``--blades``, in a development checkout, it writes
(or, with ``--check``, checks) every shipped set (``contract.SHIPPED_SETTINGS``:
the seed's ``generated/`` and the articulated rotor's ``generated/articulated_hub_xy``).

Registered with the runtime's command line through the entry point group
``groundres.commands``, so that the runtime never imports the derivation; this
module imports nothing until the command runs. Where the code goes is
``emit.destination``: ``--out DIR``; else ``generated/`` in a development
checkout for the shipped settings; else the user cache, where the runtime
finds it for a model with those settings.
"""

import sys


def register(subparsers):
    """Add the ``derive`` command to the CLI's subparsers."""
    parser = subparsers.add_parser(
        "derive",
        help="re-derive the model with SymPy and write its generated code (or check it)",
        description="Re-derive the equations from the energies and write a set of generated code "
        "(CasADi functions, C source, manifest) for the derivation settings: into --out DIR if given; "
        "else into generated/ in a development checkout (pyproject.toml beside derive/ and generated/) "
        "for the shipped settings; else into the user cache ($GROUNDRES_CACHE, default ~/.cache/groundres, "
        "folder derived/), where the runtime finds it. About a minute.",
    )
    settings = parser.add_mutually_exclusive_group()
    settings.add_argument(
        "--config", metavar="FILE",
        help="model file (TOML, any field of its configuration; checked whole) or shipped model name (seed, hammond1974) "
        "whose derivation settings (blades, rotor, support) to derive for",
    )
    settings.add_argument("--blades", type=int, default=None, metavar="N", help="number of blades N >= 3 (default 4, the shipped configuration)")
    parser.add_argument("--out", metavar="DIR", default=None, help="folder to write (or, with --check, to check)")
    parser.add_argument(
        "--check", action="store_true",
        help="only check that the generated code for these settings (default: every shipped set) "
        "is up to date with derive/; exit 1 if stale or missing",
    )
    parser.set_defaults(run=run)


def _settings(args):
    """The derivation settings given by ``--config`` or ``--blades`` (``None`` for neither)."""
    from ..runtime import contract
    from ..runtime.errors import ValidationError

    if args.config is not None:
        from ..runtime.parameters import load_model

        return contract.derivation_settings(load_model(args.config))
    if args.blades is not None:
        if args.blades < 3:
            raise ValidationError(f"--blades must be an integer >= 3, got {args.blades}")
        return contract.derivation_settings(blades=args.blades)
    return None


def run(args):
    from ..runtime import contract, generated
    from . import emit

    settings = _settings(args)
    if args.check:
        if args.out is not None:
            folders = [(args.out, settings)]
        elif settings is None:  # every shipped set
            folders = [(emit.GENERATED_DIR / contract.shipped_folder(s), s) for s in contract.SHIPPED_SETTINGS]
        elif settings in contract.SHIPPED_SETTINGS:
            folders = [(emit.GENERATED_DIR / contract.shipped_folder(settings), settings)]
        else:
            folders = [(generated.derived_dir(settings), settings)]
        stale = False
        for folder, wanted in folders:
            problems = emit.check(folder, wanted) if folder is not None else ["no cache folder (HOME unset): give --out DIR"]
            for problem in problems:
                print(f"stale: {problem}" + ("" if len(folders) == 1 else f" ({folder})"), file=sys.stderr)
            if problems and args.out is None and wanted is not None:
                print(f"run `{generated.derive_command(wanted)}` to derive it", file=sys.stderr)
            if not problems:
                print(f"{folder} is up to date")
            stale = stale or bool(problems)
        return 1 if stale else 0
    # in a development checkout, plain `groundres derive` writes every shipped set
    every = settings is None and args.out is None and emit.development_checkout()
    for wanted in contract.SHIPPED_SETTINGS if every else (settings,):
        manifest = emit.emit(args.out, wanted)
        print(f"wrote {len(manifest['functions'])} functions to {manifest['folder']} (source hash {manifest['source_hash'][:12]})")
    return 0
