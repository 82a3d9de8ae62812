#!/usr/bin/env bash
# Print the path of a Python >= 3.12 (lerobot 0.6 needs it): $PYTHON, then python3.12/3.13/3 on PATH,
# then pyenv-installed versions. Exit 1 with install advice if there is none.
set -u
ok() { "$1" -c 'import sys; sys.exit(0 if sys.version_info >= (3, 12) else 1)' >/dev/null 2>&1; }
for c in ${PYTHON:-} python3.12 python3.13 python3; do
  p=$(command -v "$c" 2>/dev/null) || continue
  if ok "$p"; then echo "$p"; exit 0; fi
done
if command -v pyenv >/dev/null 2>&1; then
  for v in $(pyenv versions --bare 2>/dev/null | grep -E '^3\.(1[2-9]|[2-9][0-9])(\.|$)' | sort -V); do
    p="$(pyenv root)/versions/$v/bin/python3"
    if ok "$p"; then echo "$p"; exit 0; fi
  done
fi
echo "error: no Python >= 3.12 found (lerobot 0.6 requires it)." >&2
echo "Install one, e.g. 'pyenv install 3.12' or your distribution's python3.12 package (with venv)," >&2
echo "or point PYTHON=/path/to/python3.12 at it." >&2
exit 1
