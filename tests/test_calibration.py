"""Calibration files (issue 34): OpenCV's cv::FileStorage (as OpenCV 4 and 5 write it), ROS
camera_info (raw and rectified) and Kalibr camchains are read to the numbers OpenCV itself
reads; malformed files are refused with the calibration file's own line and key."""

import textwrap
from pathlib import Path

import numpy as np
import pytest

from nfgen.errors import SpecError
from nfgen.spec import load_spec

cv2 = pytest.importorskip("cv2")
ROOT = Path(__file__).resolve().parents[1]
SPEC = (ROOT / "specs" / "spatial_tag.yaml").read_text()


def spec_with(tmp_path, calibration: str, text: str, name="cam.yaml"):
    (tmp_path / name).write_text(text)
    spec = SPEC.replace("calibration: cameras/webcam_640x480.yaml", f"calibration: {calibration}")
    (tmp_path / "s.yaml").write_text(spec)
    return tmp_path / "s.yaml"


def refusal(path) -> str:
    with pytest.raises(SpecError) as exc:
        load_spec(path)
    return "\n".join(f"{d.file}:{d.line}: {d.path}: {d.message}" for d in exc.value.diagnostics)


def test_an_opencv5_file_reads_as_opencv_reads_it(tmp_path):
    K = np.array([[640.5, 0, 319.25], [0, 641.75, 240.5], [0, 0, 1]])
    D = np.array([[-0.31, 0.12, 4e-4, -2e-4, -0.02]]).T
    fs = cv2.FileStorage(str(tmp_path / "cv5.yaml"), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.write("camera_matrix", K)
    fs.write("distortion_coefficients", D)
    fs.release()
    (tmp_path / "s.yaml").write_text(SPEC.replace("cameras/webcam_640x480.yaml", "cv5.yaml"))
    cam = load_spec(tmp_path / "s.yaml").camera
    assert np.array_equal(np.array(cam.A), K) and cam.sensor == (640, 480)
    assert cam.lens.model == "plumb_bob" and np.array_equal(cam.lens.coefficients, D.ravel())


def test_an_opencv4_header_and_a_fisheye_flag(tmp_path):
    text = (ROOT / "specs" / "cameras" / "webcam_640x480.yaml").read_text()
    assert text.startswith("%YAML:1.0")
    cam = load_spec(ROOT / "specs" / "spatial_tag.yaml").camera
    fs = cv2.FileStorage(str(ROOT / "specs" / "cameras" / "webcam_640x480.yaml"), cv2.FILE_STORAGE_READ)
    assert np.array_equal(np.array(cam.A), fs.getNode("camera_matrix").mat())
    assert np.array_equal(cam.lens.coefficients, fs.getNode("distortion_coefficients").mat().ravel())
    fisheye = text.replace("rows: 5", "rows: 4").replace(", -7.1e-02 ]", " ]") + "fisheye_model: 1\n"
    path = spec_with(tmp_path, "cam.yaml", fisheye)
    assert load_spec(path).camera.lens.model == "equidistant"


def test_ros_raw_and_rectified_and_kalibr(tmp_path):
    ros = ROOT / "tests" / "cameras" / "ros_rational.yaml"
    raw = load_spec(ROOT / "tests" / "rigs" / "spatial_tag_rational.yaml").camera
    assert raw.lens.model == "rational_polynomial" and raw.sensor == (752, 480) and raw.A[0][0] == 462.1
    path = spec_with(tmp_path, "{file: cam.yaml, image: rectified}", ros.read_text())
    rect = load_spec(path).camera
    assert rect.lens is None and rect.A[0] == (455.0, 0.0, 370.0)
    assert rect.y_min == (0.0, 0.0) and rect.y_max == (751.0, 479.0)     # the sensor's pixel centres
    kalibr = load_spec(ROOT / "tests" / "rigs" / "spatial_tag_fisheye.yaml").camera
    assert kalibr.lens.model == "equidistant" and kalibr.A[1][2] == 239.4


@pytest.mark.parametrize("edit, line, says", [
    (lambda t: t.replace("rows: 5", "rows: 12").replace("-7.1e-02 ]", "-7.1e-02, 0, 0, 0, 0, 0, 0, 0 ]"), 19,
     "thin-prism"),
    (lambda t: t.replace("image_height: 480\n", ""), 7, "image's size"),
    (lambda t: t.replace("!!opencv-matrix", "!!binary", 1), 14, "not allowed"),
    (lambda t: t.replace("0., 0., 1. ]", "0., 1., 1. ]"), 14, "rows"),
    (lambda t: t.replace("6.5372e+02, 0.,", "-6.5372e+02, 0.,"), 14, "positive"),
])
def test_malformed_opencv_files_are_refused_at_their_line(tmp_path, edit, line, says):
    text = edit((ROOT / "specs" / "cameras" / "webcam_640x480.yaml").read_text())
    message = refusal(spec_with(tmp_path, "cam.yaml", text))
    assert f"cam.yaml:{line}:" in message and says in message


def test_kalibr_with_two_cameras_needs_a_name_and_options_must_fit(tmp_path):
    two = (ROOT / "tests" / "cameras" / "kalibr_fisheye.yaml").read_text()
    two += textwrap.indent(two.split("cam0:\n", 1)[1], "").replace("  camera_model", "  camera_model", 1)
    two = two.replace("  rostopic: /cam0/image_raw\n  camera_model", "  rostopic: /cam0/image_raw\ncam1:\n  camera_model", 1)
    assert "2 cameras" in refusal(spec_with(tmp_path, "cam.yaml", two))
    assert load_spec(spec_with(tmp_path, "{file: cam.yaml, camera: cam1}", two)).camera.lens.model == "equidistant"
    assert "does not apply" in refusal(spec_with(tmp_path, "{file: cam.yaml, image: rectified}", two))
    assert "no such calibration file" in refusal(spec_with(tmp_path, "missing.yaml", two))


def test_a_lens_that_folds_over_inside_the_sensor_is_refused(tmp_path):
    text = (ROOT / "specs" / "cameras" / "webcam_640x480.yaml").read_text().replace("-4.12e-01, 2.28e-01", "-9.0e-01, 0.0")
    assert "folds over" in refusal(spec_with(tmp_path, "cam.yaml", text))


def test_an_edited_calibration_is_another_spec(tmp_path):
    text = (ROOT / "specs" / "cameras" / "webcam_640x480.yaml").read_text()
    a = load_spec(spec_with(tmp_path, "cam.yaml", text)).sha256
    b = load_spec(spec_with(tmp_path, "cam.yaml", text.replace("2.1e-01", "2.2e-01"))).sha256
    assert a != b


def test_validate_reports_the_ideal_image_box(capsys):
    from nfgen.cli import main

    assert main(["validate", str(ROOT / "specs" / "spatial_tag.yaml")]) == 0
    out = capsys.readouterr().out
    assert "plumb_bob lens: the ideal image box [-36.278, -15.547, 677.173, 492.747]" in out and "640 x 480" in out
