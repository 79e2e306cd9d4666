"""numba's cache goes to the user's cache folder, never into the installed package."""

import os
import subprocess
import sys

PROBE = ("import os, numba, vertexmix; print(os.environ['NUMBA_CACHE_DIR']); "
         "print(numba.config.CACHE_DIR)")


def _probe(env: dict, code: str = PROBE) -> list[str]:
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    return out.stdout.split()


def _without_cache_dir(tmp_path) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = env["HOME"] = env["LOCALAPPDATA"] = str(tmp_path)
    return env


def _expected(tmp_path) -> str:
    if sys.platform == "darwin":
        return str(tmp_path / "Library" / "Caches" / "vertexmix" / "numba")
    return str(tmp_path / "vertexmix" / "numba")


def test_default_is_the_user_cache_folder(tmp_path):
    assert _probe(_without_cache_dir(tmp_path)) == [_expected(tmp_path)] * 2


def test_numba_imported_first_still_follows(tmp_path):
    seen = _probe(_without_cache_dir(tmp_path), "import numba\n" + PROBE)
    assert seen == [_expected(tmp_path)] * 2


def test_a_chosen_folder_is_kept(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "mine"))
    assert _probe(env) == [str(tmp_path / "mine")] * 2
