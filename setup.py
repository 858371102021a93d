"""Build hook: the optional C accelerator of the KB (kb/_fastkb.c).

Everything else is declared in pyproject.toml.  The extension needs a C
compiler and SWI-Prolog's headers; when either is missing the build goes on
without it (``optional=True``) and kb/engine.py uses its ctypes path.
"""

import re
import shutil
import subprocess

from setuptools import Extension, setup


def swipl_paths():
    """(include dir, libswipl path) from ``swipl --dump-runtime-variables``."""
    swipl = shutil.which("swipl")
    if not swipl:
        return None
    try:
        out = subprocess.run([swipl, "--dump-runtime-variables"], capture_output=True, text=True,
                             timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    found = dict(re.findall(r'^(\w+)="(.*)";$', out, re.M))
    if "PLBASE" not in found or "PLLIBSWIPL" not in found:
        return None
    return found["PLBASE"] + "/include", found["PLLIBSWIPL"]


paths = swipl_paths()
extensions = []
if paths:
    include, lib = paths
    extensions.append(Extension("kb._fastkb", ["kb/_fastkb.c"], include_dirs=[include],
                                extra_link_args=[lib], optional=True))

setup(ext_modules=extensions)
