"""``groundres cache [--clear]``: where the cache of compiled code is, how large, and emptying it."""


def register(subparsers):
    parser = subparsers.add_parser(
        "cache",
        help="show where the cache of compiled code and derived sets is and how large it is; --clear empties it",
        description="The user cache ($GROUNDRES_CACHE, else $XDG_CACHE_HOME/groundres, else ~/.cache/groundres) "
        "holds the compiled C library of each set of generated code, the compiled time-domain integrators and "
        "the sets written by `groundres derive` outside a development checkout. Compiled files beyond "
        "$GROUNDRES_CACHE_MAX_MB (default 1024) are removed least recently used first; everything in it is "
        "rebuilt (or, for derived sets, re-derived) on demand.",
    )
    parser.add_argument("--clear", action="store_true", help="remove everything groundres put in the cache")
    parser.set_defaults(run=run)


def _mb(n_bytes):
    return f"{n_bytes / 2**20:.1f} MB"


def run(args):
    from .. import cache
    from ..errors import GroundresError

    info = cache.summary()
    where = info["location"] or "(none)"
    if info["problem"] is not None:
        if args.clear:
            raise GroundresError(f"the cache {where} cannot be used ({info['problem']})")
        print(f"cache: {where}: cannot be used ({info['problem']}); groundres runs on the serialized functions")
        return 0
    if args.clear:
        print(f"removed {_mb(cache.clear())} from {where}")
        return 0
    print(f"cache: {where}")
    print(f"  compiled libraries: {info['libraries'][0]} ({_mb(info['libraries'][1])})")
    print(f"  compiled integrators: {info['integrators'][0]} ({_mb(info['integrators'][1])})")
    print(f"  derived sets: {len(info['derived'])} ({_mb(sum(size for _, size, _ in info['derived']))})")
    for folder, size, settings in info["derived"]:
        what = ", ".join(f"{k} = {v}" for k, v in settings.items()) if isinstance(settings, dict) else "unreadable manifest"
        print(f"    {folder.name}: {what} ({_mb(size)})")
    print(f"  total {_mb(info['total_bytes'])}; compiled files beyond {_mb(info['max_bytes'])} "
          "are removed least recently used first (GROUNDRES_CACHE_MAX_MB)")
    return 0
