"""What every trial of a simulation shares: the spec, its truth model, the generated code of the
controller (scalar and batched Python, generated from the spec in this run) and the gains."""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from nfgen.harness import load_python
from nfgen.simulate.truth import Truth, central_difference, chain_joints

#: the generated targets a simulation uses
SIMULATION_TARGETS = ("python", "python-batch")


def generate_controller(path) -> tuple[dict, dict[str, str]]:
    """The spec (validated: an invalid one raises SpecError) and the text of its generated
    scalar and batched Python modules, plain data a worker process or a Dask worker can take."""
    from nfgen.pipeline import generate_file

    spec, files = generate_file(path, SIMULATION_TARGETS, [])
    return {"path": str(path), "name": spec.name, "text": Path(path).read_text()}, files


@dataclass
class SimulationSetup:
    spec: dict                     # the YAML, as a dict
    name: str
    truth: Truth
    py: object                     # the generated scalar module
    batch: object                  # the generated python-batch module
    manifest: dict
    q_goal: np.ndarray = field(init=False)
    y_goal: np.ndarray = field(init=False)
    y_goal_ideal: np.ndarray = field(init=False)
    circular: np.ndarray = field(init=False)   # coordinates on a circle (wrapped in errors)
    rate: float = field(init=False)            # slowest rate of the nf flow (12) at q*, 1/s
    fastest: float = field(init=False)         # its fastest rate, 1/s
    step: float = field(init=False)            # alpha of the position command
    Kp: float = field(init=False)
    Kd: np.ndarray = field(init=False)
    compensated: bool = field(init=False)
    plant: object = None                       # the Pinocchio truth plant (second order)
    _rates2: dict = field(init=False, default_factory=dict, repr=False)   # second_order_rate's, by gains

    def __post_init__(self):
        self.q_goal = np.array(self.py.Q_GOAL, dtype=float)
        self.y_goal = self.truth.image(self.q_goal[None])[0]               # what the camera measures
        self.y_goal_ideal = self.truth.ideal_image(self.q_goal[None])[0]   # the pinhole image (10)
        n = len(self.q_goal)
        cfg = self.spec["configuration"]
        circ = np.zeros(n, dtype=bool)
        if cfg["kind"] == "chain":
            limits = cfg.get("limits") or {}
            circ[:] = [j not in limits for j in cfg["joints"]]
        elif cfg["kind"] == "urdf":
            from nfgen.simulate.truth import urdf_limited
            limited = urdf_limited(cfg) if cfg.get("limits") == "from-urdf" else set(cfg.get("limits") or {})
            circ[:] = [j not in limited for j in chain_joints(self.spec)]
        else:
            circ[-1] = True          # theta of se2, and of se3's chart (31)
        self.circular = circ
        paper = self.manifest["paper"]
        self.step = float(paper.get("step") or 0.5)
        ctl = self.spec["controller"]
        self.Kp = float(ctl.get("Kp", 1.0))
        self.compensated = bool(ctl.get("gravity_compensation", False))
        # a scalar, a diagonal or a matrix (docs/spec.md); `critical`: the one nfgen computed (manifest)
        Kd = np.array(paper["Kd"] if ctl["Kd"] == "critical" else ctl["Kd"], dtype=float)
        self.Kd = Kd if Kd.ndim == 2 else np.diag(np.broadcast_to(Kd, (n,)).astype(float))
        self.rate, self.fastest = self._goal_rates()

    def _goal_rates(self) -> tuple[float, float]:
        """The smallest and largest eigenvalues of M^-1 Hess phi(q*), by central differences of
        the field (12): the local rates of the nf flow."""
        J = -central_difference(self.batch.gradient_step, self.q_goal[None], 1e-5)[0]
        lam = np.real(np.linalg.eigvals(J))
        return float(np.min(lam)), float(np.max(lam))

    def second_order_rate(self, kp_scale: float = 1.0, kd_scale: float = 1.0) -> float:
        """The slowest decay rate of (11) under (13) linearised at (q*, 0): the smallest -Re of the
        eigenvalues of [[0, I], [-M^-1 Kp Hess phi, -M^-1 (K_d + B)]], M and B the truth plant's."""
        key = (kp_scale, kd_scale)
        if key not in self._rates2:                 # asked by the laws and the limits of every chunk
            n = len(self.q_goal)
            H = self.hessian(self.q_goal[None], 1e-5)[0]
            Minv = np.linalg.inv(self.plant.mass_matrix(self.q_goal))
            A = np.block([[np.zeros((n, n)), np.eye(n)],
                          [-Minv @ (kp_scale * self.Kp * H), -Minv @ (kd_scale * self.Kd + np.diag(self.plant.viscous))]])
            self._rates2[key] = float(np.min(-np.real(np.linalg.eigvals(A))))
        return self._rates2[key]

    def hessian(self, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
        """Hess phi at each row of q (B, n, n), by central differences of the generated gradient
        (one batched call), symmetrised; NaN where a step leaves D."""
        H = central_difference(self.batch.nf_gradient, q, h)
        return 0.5 * (H + np.swapaxes(H, 1, 2))

    def wrap(self, dq: np.ndarray) -> np.ndarray:
        """A difference of configurations, its circular coordinates wrapped into (-pi, pi]."""
        dq = np.array(dq, dtype=float)
        dq[..., self.circular] = np.arctan2(np.sin(dq[..., self.circular]), np.cos(dq[..., self.circular]))
        return dq


def truth_spec(text: str, path) -> dict:
    """The spec's YAML as the truth model reads it: with the directory of the files it names (a
    calibration, a hand-eye pose) and the path of its URDF (which the truth reads itself)."""
    spec = yaml.safe_load(text)
    spec["_directory"] = str(Path(path).resolve().parent)
    if spec["configuration"]["kind"] == "urdf":
        spec["configuration"]["path"] = str(Path(path).resolve().parent / spec["configuration"]["file"])
    return spec


def load_problem(spec_data: dict, files: dict[str, str], plant: bool = False, directory=None) -> SimulationSetup:
    """The SimulationSetup of a spec from the output of `generate_controller`, its modules written to
    ``directory`` (a fresh temporary one by default) and imported."""
    directory = Path(directory or tempfile.mkdtemp(prefix="nfgen-sim-"))
    name = spec_data["name"]
    for fname, text in files.items():
        (directory / fname).write_text(text)
    import json
    manifest = json.loads(files[f"{name}.json"])
    py = load_python(directory / f"{name}.py", f"{name}_sim")
    batch = load_python(directory / f"{name}_batch.py", f"{name}_batch_sim")
    spec = truth_spec(spec_data["text"], spec_data["path"])
    p = SimulationSetup(spec=spec, name=name, truth=Truth(spec), py=py, batch=batch, manifest=manifest)
    if plant:
        from nfgen.simulate.rigid_body import TruthPlant
        p.plant = TruthPlant(spec)
    return p
