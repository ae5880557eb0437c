"""MkDocs hook: replace ``<!-- cli-reference -->`` by the ``--help`` of every command.

The reference is generated from the CLI itself at build time, so it cannot
drift from the code.
"""

import argparse

from groundres.runtime.cli import build_parser

MARKER = "<!-- cli-reference -->"


def _commands(parser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices
    return {}


def on_page_markdown(markdown, page, config, files):
    if MARKER not in markdown:
        return markdown
    parser = build_parser()
    blocks = [f"## groundres\n\n```\n{parser.format_help()}```\n"]
    for name, sub in _commands(parser).items():
        blocks.append(f"## groundres {name}\n\n```\n{sub.format_help()}```\n")
    return markdown.replace(MARKER, "\n".join(blocks))
