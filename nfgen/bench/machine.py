"""What the bench ran on: the processor, its cores, the compiler and the library versions."""

from __future__ import annotations

import os
import platform
import subprocess

from nfgen import processes


def _first(command: list[str]) -> str:
    try:
        return processes.run(command, capture_output=True, text=True, timeout=30).stdout.splitlines()[0].strip()
    except (OSError, IndexError, subprocess.SubprocessError):
        return "unknown"


def machine(flags) -> dict:
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        cpu = platform.processor() or "unknown"
    import numpy

    versions = {"python": platform.python_version(), "numpy": numpy.__version__}
    for module in ("casadi", "cv2"):
        try:
            versions[module] = __import__(module).__version__
        except ImportError:
            versions[module] = None
    return {"cpu": cpu, "cores": os.cpu_count(), "system": platform.platform(), "compiler": _first(["gcc", "--version"]),
            "flags": " ".join(flags), "versions": versions}
