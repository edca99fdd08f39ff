"""OpenCV's planar pose, solvePnP(SOLVEPNP_IPPE), as the peer of c^-1: timed per image on the
same images, from C++ where OpenCV's development files are installed (pkg-config opencv4), else
from Python (opencv-python-headless, the `vision` extra).  Never a dependency of generated code."""

from __future__ import annotations

import shutil
import timeit
from pathlib import Path

import numpy as np

from nfgen import processes

_CPP = r"""
#include <opencv2/calib3d.hpp>
#include <chrono>
#include <cstdio>
#include <vector>

static const double body[{n}][2] = {{ {body} }};
static const double images[{m}][{ny}] = {{ {images} }};

int main()
{{
    std::vector<cv::Point3d> object;
    for (int i = 0; i < {n}; ++i) object.emplace_back(body[i][0], body[i][1], 0.0);
    cv::Matx33d camera({a});
    double sink = 0.0;
    for (int k = 0; k < {m}; ++k) {{
        std::vector<cv::Point2d> points;
        for (int i = 0; i < {n}; ++i) points.emplace_back(images[k][2 * i], images[k][2 * i + 1]);
        double best = 1e30;
        for (int r = 0; r < {rounds}; ++r) {{
            auto t0 = std::chrono::steady_clock::now();
            for (int j = 0; j < 10; ++j) {{
                cv::Vec3d rvec, tvec;
                cv::solvePnP(object, points, camera, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE);
                sink += tvec[2];
            }}
            double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 10;
            best = t < best ? t : best;
        }}
        std::printf("%.6e\n", best * 1e9);
    }}
    std::fprintf(stderr, "%g\n", sink);
    return 0;
}}
"""


def cpp_ippe_times(directory: Path, body, A, images, options) -> list[float] | None:
    """ns per call of solvePnP(IPPE) from C++ for each image (the best of the rounds), or None."""
    if shutil.which("pkg-config") is None or shutil.which("g++") is None:
        return None
    flags = processes.run(["pkg-config", "--cflags", "--libs", "opencv4"], capture_output=True, text=True)
    if flags.returncode != 0:
        return None
    fmt = lambda rows: ", ".join("{" + ", ".join(repr(float(v)) for v in r) + "}" for r in rows)  # noqa: E731
    source = Path(directory) / "ippe.cpp"
    source.write_text(_CPP.format(n=len(body), m=len(images), ny=images.shape[1], body=fmt(body), images=fmt(images),
                                  a=", ".join(repr(float(v)) for v in np.ravel(A)), rounds=options.rounds))
    exe = Path(directory) / "ippe"
    link = [f for f in flags.stdout.split() if f.startswith("-I") or f in ("-lopencv_calib3d", "-lopencv_core")]
    build = processes.run(["g++", *options.flags, "-std=c++17", str(source), "-o", str(exe), *link],
                           capture_output=True, text=True)
    if build.returncode != 0:
        return None
    run = processes.run([str(exe)], capture_output=True, text=True, check=True)
    return [float(v) for v in run.stdout.split()]


def python_ippe_times(body, A, images, options, D=None) -> list[float] | None:
    """ns per call of cv2.solvePnP(IPPE) from Python for each image (the best of the rounds);
    ``D`` the lens's coefficients where the images are raw pixels."""
    try:
        import cv2
    except ImportError:
        return None
    objects = np.column_stack([body, np.zeros(len(body))])
    out = []
    for y in images:
        points = y.reshape(-1, 1, 2)
        call = lambda: cv2.solvePnP(objects, points, A, D, flags=cv2.SOLVEPNP_IPPE)  # noqa: E731
        out.append(min(timeit.repeat(call, number=10, repeat=max(1, options.rounds // 3))) / 10 * 1e9)
    return out
