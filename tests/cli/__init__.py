"""Tests of the command line, one module per command (mirroring anadyn/cli/)."""
import subprocess
import sys


def run(*args, cwd=None, flags=()):
    """``python [FLAGS] -m anadyn.cli ARGS`` in a subprocess: (exit status, stdout, stderr)."""
    p = subprocess.run([sys.executable, *flags, "-m", "anadyn.cli", *map(str, args)],
                       capture_output=True, text=True, cwd=cwd, timeout=300)
    return p.returncode, p.stdout, p.stderr
