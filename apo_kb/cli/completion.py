"""``apo-kb completion``: a shell completion script from the command line's grammar."""

from __future__ import annotations

import argparse

from .parser import build_parser

__all__ = ["completion_script"]


def completion_script(shell: str, models=(), relations=()) -> str:
    """A completion script for ``shell`` (bash, or zsh through bashcompinit),
    from the grammar above: commands, options, choices, and the knowledge's
    task model ids (after ``models``) and relation names (after ``--from``,
    ``--to``)."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    cases = []
    for name, sp in sub.choices.items():
        words = sorted({s for act in sp._actions for s in act.option_strings})
        choices = sorted({c for act in sp._actions if not act.option_strings and act.choices for c in act.choices})
        if name == "models":
            choices = sorted(models)
        cases.append(f'    {name}) opts="{" ".join(words)}"; words="{" ".join(choices)}";;')
    body = "\n".join(cases)
    valued = sorted({(s, tuple(act.choices)) for sp in sub.choices.values() for act in sp._actions
                     for s in act.option_strings if act.choices})
    option_cases = "\n".join(f'    {s}) COMPREPLY=($(compgen -W "{" ".join(c)}" -- "$cur")); return;;'
                              for s, c in valued)
    script = f"""_apo_kb() {{
  local cur="${{COMP_WORDS[COMP_CWORD]}}" prev="${{COMP_WORDS[COMP_CWORD-1]}}" cmd="${{COMP_WORDS[1]}}" opts="" words=""
  if [[ $COMP_CWORD -eq 1 ]]; then
    COMPREPLY=($(compgen -W "{" ".join(sub.choices)} -h --help -V --version" -- "$cur"))
    return
  fi
  case "$prev" in
    --from|--to) COMPREPLY=($(compgen -W "{" ".join(relations)}" -- "$cur")); return;;
{option_cases}
  esac
  case "$cmd" in
{body}
  esac
  if [[ "$cur" == -* ]]; then
    COMPREPLY=($(compgen -W "$opts" -- "$cur"))
  else
    COMPREPLY=($(compgen -W "$words" -- "$cur") $(compgen -f -- "$cur"))
  fi
}}
complete -o filenames -F _apo_kb apo-kb
"""
    if shell == "zsh":
        script = "autoload -U +X bashcompinit && bashcompinit\n" + script
    return script
