"""Reference sections of the docs, generated from the code so they cannot drift from it.

Three sections sit between marker comments, each in the page :data:`SECTION_FILES` names:

- ``cli``: every subcommand with its usage and every option, from the argparse parsers;
- ``config``: every config key with its unit, default and flag, from the commands' Schemas;
- ``assumptions``: servotraj's decisions where the thesis is silent, from
  :data:`servotraj.report.ASSUMPTIONS` (the same list the HTML report shows).

``python -m servotraj.docs`` rewrites them (``make readme``); ``python -m servotraj.docs --check``
exits 1 if any is stale (a test runs the check). The README itself is one screen and links these pages.
"""
from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from .config import Schema

__all__ = ["cli_reference", "config_reference", "assumptions_reference", "schemas", "subparsers",
           "render_sections", "update_readme", "update_docs", "main", "SECTIONS", "SECTION_FILES"]

#: Generated sections, in order, by marker name.
SECTIONS = ("cli", "config", "assumptions")

#: The page (relative to the repository root) that holds each generated section.
SECTION_FILES = {"cli": "docs/reference.md", "config": "docs/reference.md", "assumptions": "docs/thesis.md"}


def _begin(name: str) -> str:
    return f"<!-- BEGIN GENERATED {name}: edit python/servotraj/docs.py, then run `python -m servotraj.docs` -->"


def _end(name: str) -> str:
    return f"<!-- END GENERATED {name} -->"


def _cell(text: object) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ").strip()


def subparsers(parser: Optional[argparse.ArgumentParser] = None) -> Dict[str, argparse.ArgumentParser]:
    """The CLI's subcommand parsers by name, in the order ``servotraj --help`` lists them."""
    if parser is None:
        from .cli import build_parser

        parser = build_parser()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _help(action: argparse.Action, parser: argparse.ArgumentParser) -> str:
    text = action.help or ""
    if "%(" in text:
        params = {k: v for k, v in vars(action).items() if v is not argparse.SUPPRESS}
        params["prog"] = parser.prog
        try:
            text = text % params
        except (KeyError, TypeError, ValueError):
            pass
    return text


def _option_rows(parser: argparse.ArgumentParser) -> List[Tuple[str, str]]:
    rows = []
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        if action.option_strings:
            flags = ", ".join(action.option_strings)
            if action.nargs != 0 and not isinstance(action, argparse.BooleanOptionalAction):
                metavar = action.metavar or action.dest.upper()
                flags = f"{flags} {metavar}"
        else:
            flags = action.metavar or action.dest
        rows.append((f"`{flags}`", _cell(_help(action, parser))))
    return rows


def cli_reference(parser: Optional[argparse.ArgumentParser] = None) -> str:
    """Markdown: one subsection per subcommand, with its usage line and a table of its options."""
    out: List[str] = ["Every command prints `--help`. Bad input exits 2 with one line naming the key, file or value; "
                      "\"no solution\" exits 1; nothing is left half-written.", ""]
    for name, sub in subparsers(parser).items():
        usage = " ".join(sub.format_usage().split())
        if usage.startswith("usage: "):
            usage = usage[len("usage: "):]
        out += [f"### `servotraj {name}`", ""]
        if sub.description:
            out += [sub.description, ""]
        out += ["```", usage, "```", "", "| option | meaning |", "|---|---|"]
        out += [f"| {flag} | {text} |" for flag, text in _option_rows(sub)]
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def _modules() -> Iterable[object]:
    import servotraj

    for info in pkgutil.walk_packages(servotraj.__path__, "servotraj."):
        if info.name.rsplit(".", 1)[-1].startswith("_") or info.name.endswith(".__main__"):
            continue
        try:
            yield importlib.import_module(info.name)
        except ImportError:  # pragma: no cover - an optional module whose dependency is absent
            continue


def schemas() -> List[Tuple[str, Schema]]:
    """Every config Schema of the package, as (command, schema), by the command that uses it."""
    found: Dict[int, Tuple[str, Schema]] = {}
    for module in _modules():
        name = module.__name__  # type: ignore[attr-defined]
        for value in vars(module).values():
            if not isinstance(value, Schema):
                continue
            label = name.rsplit(".", 1)[-1]
            known = found.get(id(value))
            # A schema imported into servotraj.commands.<cmd> is labelled by that command.
            if known is None or (".commands." in name and ".commands." not in known[0]):
                found[id(value)] = (name if ".commands." in name else label, value)
    out = []
    for name, schema in found.values():
        out.append((name.rsplit(".", 1)[-1].replace("_", "-"), schema))  # commands/coop_sweep.py: coop-sweep
    return sorted(out, key=lambda item: item[0])


def _default(value: object) -> str:
    if value is None:
        return "(none)"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_default(v) for v in value) + "]"
    return f"{value:g}" if isinstance(value, float) else str(value)


def config_reference() -> str:
    """Markdown: for each command with a config Schema, a table of its TOML keys."""
    found = schemas()
    out: List[str] = ["Settings come, in order, from the defaults below, the TOML file given by `--config`, and "
                      "the flags. An unknown key or a value out of its range is refused with the key's name.", ""]
    if not found:
        return "\n".join(out + ["No command has config keys yet.", ""])
    for command, schema in found:
        out += [f"### `servotraj {command} --config FILE.toml`", "",
                "| table | key | unit | default | flag | meaning |", "|---|---|---|---|---|---|"]
        for table, key in schema.keys():
            where = f"[{table}]" if table else "(top level)"
            flag = f"`{key.flag}`" if key.flag else ""
            out.append(f"| {where} | `{key.name}` | {_cell(key.unit)} | `{_cell(_default(key.default))}` | {flag} "
                       f"| {_cell(key.help)} |")
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def assumptions_reference() -> str:
    """Markdown: servotraj's decisions where the thesis is silent or ambiguous."""
    from .assumptions import ASSUMPTIONS

    out = ["| chapter | topic | the thesis | servotraj's decision |", "|---|---|---|---|"]
    for a in ASSUMPTIONS:
        out.append(f"| {a.chapter} | {_cell(a.topic)} | {_cell(a.thesis)} | {_cell(a.decision)} |")
    return "\n".join(out) + "\n"


def render_sections() -> Dict[str, str]:
    """The text of every generated section, by name."""
    return {"cli": cli_reference(), "config": config_reference(), "assumptions": assumptions_reference()}


def update_readme(path: Path | str, check: bool = False, names: Optional[Iterable[str]] = None) -> List[str]:
    """Rewrite the generated sections ``names`` (default: all) of the page at ``path``; returns the names that changed.

    With ``check``, nothing is written. A section whose markers are missing is an error
    (ValueError), so a restructured page cannot silently lose its reference.
    """
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    wanted_names = list(SECTIONS if names is None else names)
    changed = []
    for name, body in render_sections().items():
        if name not in wanted_names:
            continue
        begin, end = _begin(name), _end(name)
        i, j = text.find(begin), text.find(end)
        if i < 0 or j < i:
            raise ValueError(f"{path}: markers for the generated section {name!r} are missing:\n{begin}\n{end}")
        current = text[i + len(begin):j]
        wanted = "\n" + body
        if current != wanted:
            changed.append(name)
            text = text[:i + len(begin)] + wanted + text[j:]
    if changed and not check:
        path.write_text(text, encoding="utf-8")
    return changed


def update_docs(root: Path | str = ".", check: bool = False) -> List[str]:
    """Rewrite every generated section in its page under ``root``; returns "page: section" for each that changed."""
    root = Path(root)
    changed = []
    for page in dict.fromkeys(SECTION_FILES.values()):
        names = [n for n, f in SECTION_FILES.items() if f == page]
        changed += [f"{page}: {n}" for n in update_readme(root / page, check=check, names=names)]
    return changed


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m servotraj.docs [--check] [ROOT]``: regenerate (or check) the generated sections under ROOT."""
    p = argparse.ArgumentParser(prog="python -m servotraj.docs", description=__doc__.splitlines()[0])
    p.add_argument("root", nargs="?", default=".", help="the repository root holding docs/ (default .)")
    p.add_argument("--check", action="store_true", help="exit 1 if a generated section is stale; write nothing")
    args = p.parse_args(argv)
    try:
        changed = update_docs(args.root, check=args.check)
    except (OSError, ValueError) as e:
        print(f"servotraj.docs: error: {e}", file=sys.stderr)
        return 2
    if args.check and changed:
        print(f"stale generated sections: {', '.join(changed)} (run python -m servotraj.docs)", file=sys.stderr)
        return 1
    if not args.check:
        print(f"updated {', '.join(changed)}" if changed else "generated sections up to date")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
