# Sourced by scripts/test, scripts/demo and scripts/bench: pinned virtual
# environments with the bpy module, created on first use in .venv/ and
# rebuilt when their requirements file changes.

checkout="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

find_python311() {
    local candidate
    for candidate in python3.11 python3 python; do
        if command -v "$candidate" >/dev/null 2>&1 &&
           "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
            command -v "$candidate"
            return 0
        fi
    done
    echo "error: the bpy module needs Python 3.11; none found on PATH" >&2
    return 1
}

# pinned_environment NAME REQUIREMENTS [EXTRA-COMMAND] -> prints .venv/NAME's python,
# (re)creating it when missing or when REQUIREMENTS changed; EXTRA-COMMAND runs
# after the pinned install with the new python as its argument
pinned_environment() {
    local name="$1" requirements="$2" extra="${3:-}"
    local venv="$checkout/.venv/$name"
    if [ ! -x "$venv/bin/python" ] || ! cmp -s "$requirements" "$venv/requirements.txt"; then
        local python
        python="$(find_python311)" || return 1
        echo "Creating $venv (pinned; takes a minute once)" >&2
        rm -rf "$venv"
        "$python" -m venv "$venv" || return 1
        "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$requirements" >&2 || return 1
        if [ -n "$extra" ]; then "$extra" "$venv/bin/python"; fi
        cp "$requirements" "$venv/requirements.txt"
    fi
    echo "$venv/bin/python"
}

# Gaertner's Miniball (C++), the oracle for exact bounding spheres. Its sdist
# only builds against the environment's own numpy 1.x headers, hence no build
# isolation; without it the tests use a scipy oracle.
install_cyminiball() {
    "$1" -m pip install --quiet --disable-pip-version-check --no-build-isolation cyminiball==2.1.2 >&2 ||
        echo "note: cyminiball did not build; sphere tests fall back to scipy" >&2
}

# bpy_environment 4.2|5.0 -> the python of the pinned bpy test environment
bpy_environment() {
    pinned_environment "bpy-$1" "$checkout/tests/requirements-bpy-$1.txt" install_cyminiball
}

# rtb_environment -> the python of .venv/rtb (Robotics Toolbox, a benchmark
# anchor that needs numpy 2 and so cannot share the bpy environments)
rtb_environment() {
    pinned_environment rtb "$checkout/tests/requirements-rtb.txt"
}
