"""Tab completion of mazebot_lab's overrides in bash (and zsh through bashcompinit), for
both ``mazebot-lab ...`` and ``python -m mazebot_lab ...``.

Enable it with ``eval "$(python -m mazebot_lab.completion)"`` (e.g. in ~/.bashrc). Hydra's
own script (``--shell-completion install=bash``) completes ``mazebot-lab`` and
``python FILE.py`` only; this one also recognises ``python -m mazebot_lab`` and asks Hydra
for the choices as if the line had been typed as ``mazebot-lab``. Other ``python``
command lines complete file names as usual.
"""

from __future__ import annotations

SCRIPT = r"""
_mazebot_lab_complete() {
    local word="${COMP_WORDS[COMP_CWORD]}" helper rest
    if [[ "${COMP_WORDS[0]}" == "mazebot-lab" ]]; then
        helper="mazebot-lab"
        rest="${COMP_LINE#*mazebot-lab}"
    elif [[ "${COMP_WORDS[1]}" == "-m" && "${COMP_WORDS[2]}" == "mazebot_lab" \
            && $COMP_CWORD -gt 2 ]]; then
        helper="${COMP_WORDS[0]} -m mazebot_lab"
        rest="${COMP_LINE#*-m mazebot_lab}"
    else
        COMPREPLY=($(compgen -f -- "$word"))
        return 0
    fi
    local choices
    choices=$(COMP_LINE="mazebot-lab${rest}" $helper -sc query=bash 2>/dev/null)
    COMPREPLY=($(compgen -o nospace -o default -W "$choices" -- "$word"))
}
complete -o nospace -o default -F _mazebot_lab_complete mazebot-lab
complete -o nospace -o default -F _mazebot_lab_complete python python3
"""


def main() -> None:
    print(SCRIPT.strip())


if __name__ == "__main__":
    main()
