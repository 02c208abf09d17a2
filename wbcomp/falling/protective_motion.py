"""The protective falling motion: optimised reduced-model fall mapped to whole-body joint targets.

:func:`generate` runs the off-line optimisation of :mod:`wbcomp.falling.fall_optimization`
with both models (two-phase TIPF + IPF, and the single IPF for comparison), maps the
two-phase optimum to whole-body joint trajectories with
:class:`wbcomp.falling.wholebody.WholeBodyFallMap` and adds the arm motion:

* the arms move from the standing posture to a protective posture (elbows bent by
  ``elbow_flexion``) with a quintic smoothstep that ends at ``arm_ready_time`` (later if
  the joint velocity limits need it);
* the forward swing of the protective posture, a rotation of the shoulder→hand vector
  about the lateral axis posed by inverse kinematics
  (:func:`wbcomp.falling.arm_posture.swing_arm`: a shoulder pitch joint alone on BHR-6P, the
  three shoulder joints on Talos), is solved (fixed-point iteration) so that, with the base
  following the model, the shoulder→hand line points ``arm_contact_angle`` ahead of the
  downward vertical when the hands first reach the ground: the hands land ahead of the
  shoulders and of the chest, the compliant arms then cushion the torso.

The result is a :class:`ProtectiveMotion` (times, joint targets, modelled base trajectory,
contact times, metadata). :func:`load_protective_motion` caches it reproducibly: it first
looks for the committed data file ``wbcomp/falling/data/protective_motion_<robot>.npz``
(BHR-6P and Talos),
then for a generated file in the cache directory (``$WBCOMP_CACHE_DIR`` or
``~/.cache/wbcomp``); a file is used only if its settings hash (robot description, joint
limits, configuration and model version) matches, otherwise the motion is regenerated
(deterministically) and written to the cache directory. Regenerate the committed files with
``python -m wbcomp.falling`` (BHR-6P) and ``python -m wbcomp.falling talos``.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import ControlError, ParameterError
from .arm_posture import (
    shoulder_centre,
    shoulder_joints,
    strut_arm,
    strut_length,
    swing_arm,
    swing_range,
)
from .arm_strategy import choose_arm_strategy, resting_torque_ratio
from .config import ProtectiveMotionConfig
from .fall_optimization import (
    FallOptimizationResult,
    FallProblem,
    ModelComparison,
    compare_models,
    optimize_fall,
)
from .fall_simulation import FallSimulation
from .profiles import smoothstep, trapezoid
from .wholebody import WholeBodyFallMap

MODEL_VERSION = 1
"""Bumped whenever the models, the optimisation or the mapping change their results."""

DATA_DIR = Path(__file__).resolve().parent / "data"
"""Folder of the committed protective-motion data files."""


@dataclass(frozen=True)
class ProtectiveMotion:
    """Whole-body protective falling motion, as a function of the time since the trigger.

    Attributes:
        times: (n,) [s] sample times, from 0 (fall detected) to the end of the hold.
        q: (n, n_joints) [rad] joint targets, in ``joint_names`` order.
        joint_names: actuated joint names.
        base_position: (n, 3) [m] modelled base position (the base following the model; for
            checks and visualisation, not a command).
        base_quaternion: (n, 4) modelled base orientation (x, y, z, w).
        knee_contact_time: [s] modelled knee touchdown.
        hand_contact_time: [s] modelled first hand touchdown (NaN if the hands never reach).
        chest_contact_time: [s] modelled chest touchdown (end of the model).
        metadata: settings hash, optimisation results, comparison (JSON-serialisable).
    """

    times: np.ndarray
    q: np.ndarray
    joint_names: tuple[str, ...]
    base_position: np.ndarray
    base_quaternion: np.ndarray
    knee_contact_time: float
    hand_contact_time: float
    chest_contact_time: float
    metadata: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = self.times.shape[0]
        if self.times.ndim != 1 or n < 2 or np.any(np.diff(self.times) <= 0.0):
            raise ParameterError("times", self.times.shape, "must be increasing, >= 2 samples")
        if self.q.shape != (n, len(self.joint_names)):
            raise ParameterError("q", self.q.shape, f"must have shape ({n}, n_joints)")

    @property
    def duration(self) -> float:
        """[s] time of the last sample (the final posture is held after it)."""
        return float(self.times[-1])

    def _locate(self, t: float) -> tuple[int, float]:
        times = self.times
        t = min(max(float(t), float(times[0])), float(times[-1]))
        i = int(np.searchsorted(times, t, side="right")) - 1
        i = min(max(i, 0), len(times) - 2)
        s = (t - times[i]) / (times[i + 1] - times[i])
        return i, s

    def sample(self, t: float) -> np.ndarray:
        """Joint targets (n_joints,) [rad] at ``t`` [s] after the trigger (linear, held outside)."""
        i, s = self._locate(t)
        return (1.0 - s) * self.q[i] + s * self.q[i + 1]

    def configuration(self, t: float) -> np.ndarray:
        """Modelled full configuration (nq,) at ``t``: base pose following the model + joints."""
        i, s = self._locate(t)
        pos = (1.0 - s) * self.base_position[i] + s * self.base_position[i + 1]
        q0, q1 = self.base_quaternion[i], self.base_quaternion[i + 1]
        if float(q0 @ q1) < 0.0:
            q1 = -q1
        quat = (1.0 - s) * q0 + s * q1
        quat /= np.linalg.norm(quat)
        return np.concatenate([pos, quat, self.sample(t)])

    def save(self, path: str | Path) -> None:
        """Write to a ``.npz`` file (arrays + JSON metadata)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(
            path,
            times=self.times,
            q=self.q,
            base_position=self.base_position,
            base_quaternion=self.base_quaternion,
            contact_times=np.array(
                [self.knee_contact_time, self.hand_contact_time, self.chest_contact_time]
            ),
            joint_names=np.array(self.joint_names),
            metadata=np.array(json.dumps(self.metadata, sort_keys=True)),
        )

    @classmethod
    def load(cls, path: str | Path) -> ProtectiveMotion:
        """Read a file written by :meth:`save`."""
        with np.load(Path(path), allow_pickle=False) as f:
            contact = f["contact_times"]
            return cls(
                times=f["times"],
                q=f["q"],
                joint_names=tuple(str(n) for n in f["joint_names"]),
                base_position=f["base_position"],
                base_quaternion=f["base_quaternion"],
                knee_contact_time=float(contact[0]),
                hand_contact_time=float(contact[1]),
                chest_contact_time=float(contact[2]),
                metadata=json.loads(str(f["metadata"])),
            )


# ---------------------------------------------------------------------------------- mapping
class _Mapper:
    """Samples the two-phase optimum on the output grid and builds whole-body postures."""

    def __init__(self, wmap: WholeBodyFallMap, sim: FallSimulation, config: ProtectiveMotionConfig):
        self.wmap = wmap
        self.robot = wmap.robot
        self.cfg = config
        ev = sim.events
        if not (sim.ended and math.isfinite(ev.knee_time)):
            raise ControlError("the optimised fall has no knee and chest touchdown to map")
        self.t_knee = float(ev.knee_time)
        self.t_chest = float(ev.chest_time)
        period = config.sample_period
        grid = np.arange(0.0, self.t_chest, period)
        grid = np.union1d(grid, [self.t_knee, self.t_chest])
        grid = grid[np.concatenate([[True], np.diff(grid) > 1e-9])]
        # the knee touchdown is sampled twice in ``sim`` (before/after the impact); the
        # mapped quantities are continuous there, keep the first of duplicated times
        keep = np.concatenate([[True], np.diff(sim.t) > 0.0])
        t_sim = sim.t[keep]
        self.times = grid
        self.knee_angle = np.interp(grid, t_sim, sim.knee_angle[keep])
        self.flywheel = np.interp(grid, t_sim, sim.flywheel[keep])
        self.lower_leg = np.interp(grid, t_sim, sim.lower_leg_angle[keep])
        robot = self.robot
        self.arm_idx = {side: wmap.arms[side] for side in ("left", "right")}
        self.q_body = np.array(
            [wmap.joint_angles(k, f) for k, f in zip(self.knee_angle, self.flywheel, strict=True)]
        )
        self.base = [
            wmap.base_placement(q, b) for q, b in zip(self.q_body, self.lower_leg, strict=True)
        ]
        self.hand_fids = [robot.frame_id(robot.frames.l_hand), robot.frame_id(robot.frames.r_hand)]

    def arm_targets(self, forward: float) -> dict[str, np.ndarray]:
        """Protective arm posture per side (arm chain angles) for a forward swing [rad]."""
        out = {}
        for side in ("left", "right"):
            q = swing_arm(self.robot, self.wmap.q_bent, side, forward)
            out[side] = q[7:][self.arm_idx[side]]
        return out

    def arm_duration(self, targets: Mapping[str, np.ndarray]) -> float:
        """Duration of the arm swing: ``arm_ready_time``, longer if the velocity limits need it."""
        return max(self.cfg.arm_ready_time, self._slowest(targets, 1.875), 1e-3)

    def _slowest(self, targets: Mapping[str, np.ndarray], factor: float) -> float:
        """[s] largest ``factor`` x travel / (95 % of the velocity limit) of any arm joint."""
        vmax = np.asarray(self.robot.v_max)
        need = 0.0
        for side, target in targets.items():
            idx = self.arm_idx[side]
            delta = np.abs(target - self.wmap.q_stand_joints[idx])
            need = max(need, float(np.max(factor * delta / (0.95 * vmax[idx]))))
        return need

    def _arm_motion(self, targets: Mapping[str, np.ndarray], s: np.ndarray) -> np.ndarray:
        """(n, n_joints) body targets, each arm moved from standing to ``targets`` by ``s``.

        ``s`` is the (n, 1) profile, from 0 to 1.
        """
        q = self.q_body.copy()
        for side, target in targets.items():
            idx = self.arm_idx[side]
            start = self.wmap.q_stand_joints[idx]
            q[:, idx] = start + s * (target - start)
        return q

    def joint_trajectory(self, forward: float) -> tuple[np.ndarray, float]:
        """(n, n_joints) joint targets with the arm swing, and the arm duration."""
        targets = self.arm_targets(forward)
        duration = self.arm_duration(targets)
        return self._arm_motion(targets, smoothstep(self.times / duration)[:, None]), duration

    def configuration(self, q_joints: np.ndarray, t: float) -> np.ndarray:
        """(nq,) modelled configuration at the grid sample of ``t`` [s]."""
        i = min(int(np.searchsorted(self.times, t)), len(self.times) - 1)
        T = self.base[i]
        return self.robot.configuration(q_joints[i], T.translation, T.rotation)

    def strut_targets(
        self, t_land: float, bounded: bool = True
    ) -> tuple[dict[str, np.ndarray], float]:
        """Strut arm posture per side (arm chain angles) for hands landing at ``t_land`` [s].

        Each shoulder joint stays within the reach of ``t_land`` at 95 % of its velocity
        limit (less the rate ramps), or anywhere in its range if not ``bounded``. Returns
        the targets and the largest angle [rad] of a shoulder→hand line from the downward
        vertical.
        """
        robot, ramp = self.robot, self.cfg.arm_ramp_time
        q = self.configuration(self.q_body, t_land)
        stand, vmax = np.asarray(robot.q_stand), np.asarray(robot.v_max)
        out, tilt = {}, 0.0
        for side in ("left", "right"):
            qi = np.array([robot.joint_q_index(j) for j in shoulder_joints(robot, side)])
            reach = 0.95 * vmax[qi - 7] * max(t_land - ramp, 0.0) if bounded else math.inf
            q_side, angle = strut_arm(robot, q, side, (stand[qi] - reach, stand[qi] + reach))
            out[side] = q_side[7:][self.arm_idx[side]]
            tilt = max(tilt, angle)
        return out, tilt

    def travel_time(self, targets: Mapping[str, np.ndarray]) -> float:
        """[s] shortest trapezoidal-rate step to ``targets`` at 95 % of the velocity limits."""
        ramp = self.cfg.arm_ramp_time
        return max(2.0 * ramp, self._slowest(targets, 1.0) + ramp)

    def strut_trajectory(self, t_land: float) -> tuple[np.ndarray, float]:
        """(n, n_joints) joint targets with the strut arm motion, and its duration [s].

        Every arm joint moves on one trapezoidal-rate step (:func:`trapezoid`) whose
        duration lets the one of the largest travel run at 95 % of its velocity limit.
        """
        targets, _ = self.strut_targets(t_land)
        ramp = self.cfg.arm_ramp_time
        need = self.travel_time(targets)
        return self._arm_motion(targets, trapezoid(self.times / need, ramp / need)[:, None]), need

    def solve_strut(self) -> float:
        """Hand touchdown time [s] of the strut: fixed point of the planned and the reached.

        The posture planned for a touchdown at ``t`` lands the hands at ``t'``; ``t`` ← ``t'``
        (halfway steps) from the knee touchdown on, within the chest touchdown.
        """
        t = self.t_knee
        for _ in range(60):
            q, _ = self.strut_trajectory(t)
            reached = self.first_contact(self.hand_heights(q))
            new = min(reached, self.t_chest)
            if abs(new - t) < 1e-4:
                return new
            t = 0.5 * (t + new)
        return t

    def hand_heights(self, q_joints: np.ndarray) -> np.ndarray:
        """(n,) [m] lowest hand contact point height along the modelled motion."""
        robot = self.robot
        model, data = robot.model, robot.data
        out = np.empty(len(self.times))
        for i, (qj, T) in enumerate(zip(q_joints, self.base, strict=True)):
            q = robot.configuration(qj, T.translation, T.rotation)
            pin.forwardKinematics(model, data, q)
            out[i] = min(
                pin.updateFramePlacement(model, data, fid).translation[2] for fid in self.hand_fids
            )
        return out

    def first_contact(self, heights: np.ndarray) -> float:
        """Time [s] the hands first reach the ground (linear interpolation), inf if never."""
        below = np.nonzero(heights <= 0.0)[0]
        if below.size == 0:
            return math.inf
        i = int(below[0])
        if i == 0:
            return 0.0
        h0, h1 = heights[i - 1], heights[i]
        t0, t1 = self.times[i - 1], self.times[i]
        return float(t0 + (t1 - t0) * h0 / (h0 - h1))

    def arm_angle(self, q_joints: np.ndarray, t: float) -> float:
        """Angle [rad] of the left shoulder→hand line from the downward vertical at ``t``."""
        robot = self.robot
        i = min(int(np.searchsorted(self.times, t)), len(self.times) - 1)
        T = self.base[i]
        q = robot.configuration(q_joints[i], T.translation, T.rotation)
        shoulder = shoulder_centre(robot, q, "left")
        hand = robot.fk(q).oMf[self.hand_fids[0]].translation
        return math.atan2(float(hand[0] - shoulder[0]), float(shoulder[2] - hand[2]))

    def solve_forward(self) -> tuple[float, float]:
        """Forward shoulder swing [rad] and hand touchdown time [s] of the protective posture.

        Fixed point: swing ← swing + (arm_contact_angle − arm angle at the hand touchdown),
        within the swings both arms reach (:func:`~wbcomp.falling.arm_posture.swing_range`,
        with a shoulder pitch joint its range); if the hands never touch before the chest,
        the arm angle is taken at the chest touchdown.
        """
        ranges = [swing_range(self.robot, self.wmap.q_bent, side) for side in ("left", "right")]
        lo, hi = max(r[0] for r in ranges), min(r[1] for r in ranges)
        forward = min(max(0.0, lo), hi)
        t_hand = math.inf
        for _ in range(50):
            q, _ = self.joint_trajectory(forward)
            t_hand = self.first_contact(self.hand_heights(q))
            t_eval = t_hand if math.isfinite(t_hand) else self.t_chest
            step = self.cfg.arm_contact_angle - self.arm_angle(q, t_eval)
            new = min(max(forward + 0.8 * step, lo), hi)
            if abs(new - forward) < 1e-5:
                forward = new
                break
            forward = new
        q, _ = self.joint_trajectory(forward)
        return forward, self.first_contact(self.hand_heights(q))


def _events_dict(result: FallOptimizationResult) -> dict[str, Any]:
    ev = result.simulation.events._asdict()
    out: dict[str, Any] = {k: (list(v) if isinstance(v, tuple) else v) for k, v in ev.items()}
    out.update(
        x=[float(v) for v in result.x],
        objective=result.objective,
        feasible=result.feasible,
        success=result.success,
        message=result.message,
        iterations=result.iterations,
        evaluations=result.evaluations,
        constraints=[float(v) for v in result.constraints],
    )
    return _jsonable(out)


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None if math.isnan(obj) else ("inf" if obj > 0 else "-inf")
    return obj


def settings_hash(robot: Any, config: ProtectiveMotionConfig) -> str:
    """SHA-256 of everything the protective motion depends on (robot, limits, settings)."""
    wmap = WholeBodyFallMap(robot, config)

    def rounded(values: Any) -> list[str]:
        return [f"{float(v):.9g}" for v in np.ravel(values)]

    payload = {
        "version": MODEL_VERSION,
        "robot": robot.name,
        "joint_names": list(robot.joint_names),
        "q_stand": rounded(robot.q_stand),
        "limits": [rounded(robot.q_min), rounded(robot.q_max), rounded(robot.v_max),
                   rounded(robot.tau_max)],
        "model": json.loads(json.dumps(asdict(wmap.model), default=float)),
        "config": config.to_dict(),
        "hand_frames": [robot.frames.l_hand, robot.frames.r_hand],
    }  # fmt: skip
    text = json.dumps(_round_floats(payload), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _round_floats(obj: Any) -> Any:
    if isinstance(obj, float):
        return f"{obj:.9g}"
    if isinstance(obj, dict):
        return {k: _round_floats(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_round_floats(v) for v in obj]
    return obj


def fall_problem(
    wmap: WholeBodyFallMap,
    config: ProtectiveMotionConfig,
    shoulder_hold: tuple[float, float] = (0.0, 0.0),
) -> FallProblem:
    """The reduced-model fall of a robot for a configuration (initial state after the trigger).

    ``shoulder_hold``: (height [m], until [s]) the shoulders keep (0 s: no constraint).
    """
    model = wmap.model
    return FallProblem(
        shoulder_height=shoulder_hold[0],
        shoulder_hold=shoulder_hold[1],
        model=model,
        initial_angle=model.stand_angle + config.initial_tilt,
        initial_rate=config.initial_tilt_rate,
        two_phase=True,
        min_duration=config.min_segment_duration,
        max_duration=config.max_segment_duration,
        settings=config.optimizer,
    )


def map_to_whole_body(
    wmap: WholeBodyFallMap,
    simulation: FallSimulation,
    config: ProtectiveMotionConfig | None = None,
    metadata: Mapping[str, Any] | None = None,
) -> ProtectiveMotion:
    """Whole-body protective motion of a two-phase reduced-model fall.

    Args:
        wmap: robot ↔ reduced-model map.
        simulation: the two-phase fall (knee and chest touchdowns).
        config: configuration (arm posture, sampling, hold time).
        metadata: extra metadata to store.

    Raises:
        ControlError: if the fall has no knee/chest touchdown, or a joint target leaves the
            robot's joint range.
    """
    config = config or wmap.config
    robot = wmap.robot
    mapper = _Mapper(wmap, simulation, config)
    forward, t_hand = mapper.solve_forward()
    q, arm_duration = mapper.joint_trajectory(forward)
    t_eval = t_hand if math.isfinite(t_hand) else mapper.t_chest
    swing_ratio = resting_torque_ratio(robot, mapper.configuration(q, t_eval))
    t_strut = mapper.solve_strut()
    q_strut, strut_duration = mapper.strut_trajectory(t_strut)
    strut_ratio = resting_torque_ratio(robot, mapper.configuration(q_strut, t_strut))
    ratio_max = config.arm_max_torque_ratio
    strategy = choose_arm_strategy(config.arm_strategy, swing_ratio, strut_ratio, ratio_max)
    if strategy == "strut":
        q, arm_duration, t_hand = q_strut, strut_duration, t_strut
    base = mapper.base
    times = mapper.times
    # hold the final posture
    if config.hold_time > 0.0:
        extra = np.arange(config.sample_period, config.hold_time + 1e-12, config.sample_period)
        times = np.concatenate([times, times[-1] + extra])
        q = np.vstack([q, np.repeat(q[-1:], len(extra), axis=0)])
        base = base + [base[-1]] * len(extra)
    lo, hi = np.asarray(robot.q_min), np.asarray(robot.q_max)
    bad = np.nonzero(np.any((q < lo - 1e-9) | (q > hi + 1e-9), axis=0))[0]
    if bad.size:
        names = [robot.joint_names[i] for i in bad]
        raise ControlError(f"protective motion leaves the joint range of {names}")
    meta = dict(metadata or {})
    meta.update(
        shoulder_forward_swing_rad=forward,
        arm_duration_s=arm_duration,
        arm_strategy=strategy,
        arms_carry=min(swing_ratio, strut_ratio) <= ratio_max,
        swing_torque_ratio=swing_ratio,
        strut_torque_ratio=strut_ratio,
        strut_tilt_rad=mapper.strut_targets(t_strut)[1],
        strut_hand_contact_time_s=t_strut,
        strut_travel_s=mapper.travel_time(mapper.strut_targets(t_strut, bounded=False)[0]),
    )
    return ProtectiveMotion(
        times=times,
        q=q,
        joint_names=tuple(robot.joint_names),
        base_position=np.array([T.translation for T in base]),
        base_quaternion=np.array([pin.Quaternion(T.rotation).coeffs() for T in base]),
        knee_contact_time=mapper.t_knee,
        hand_contact_time=t_hand if math.isfinite(t_hand) else math.nan,
        chest_contact_time=mapper.t_chest,
        metadata=_jsonable(meta),
    )


def generate(
    robot: Any, config: ProtectiveMotionConfig | None = None
) -> tuple[ProtectiveMotion, ModelComparison]:
    """Optimise (both models, deterministic) and map the protective motion of ``robot``.

    Args:
        robot: the :class:`wbcomp.Robot`.
        config: protective-motion configuration (defaults if None).

    Returns:
        The whole-body :class:`ProtectiveMotion` of the two-phase optimum, and the
        two-phase vs single-model :class:`ModelComparison`.
    """
    config = config or ProtectiveMotionConfig()
    wmap = WholeBodyFallMap(robot, config)
    comparison = compare_models(fall_problem(wmap, config))
    if not comparison.two_phase.feasible:
        raise ControlError(
            "the two-phase protective-motion optimisation found no feasible solution "
            f"(constraints {np.round(comparison.two_phase.constraints, 4).tolist()})"
        )
    metadata = {
        "settings_hash": settings_hash(robot, config),
        "model_version": MODEL_VERSION,
        "robot": robot.name,
        "two_phase": _events_dict(comparison.two_phase),
        "single": _events_dict(comparison.single),
        "chest_force_reduction": comparison.chest_force_reduction,
        "chest_speed_reduction": comparison.chest_speed_reduction,
        "reduced_model": json.loads(json.dumps(asdict(wmap.model), default=float)),
    }
    motion = map_to_whole_body(wmap, comparison.two_phase.simulation, config, metadata)
    return strut_fall(wmap, config, motion, metadata) or motion, comparison


def strut_fall(
    wmap: WholeBodyFallMap,
    config: ProtectiveMotionConfig,
    motion: ProtectiveMotion,
    metadata: Mapping[str, Any],
) -> ProtectiveMotion | None:
    """The strut motion on a fall re-optimised to keep the shoulders up until the arms are posed.

    Tried when the first fall leaves the robot unsupported: ``auto`` with neither arm
    posture carrying it, or a forced ``strut`` that does not. The shoulders then keep the
    straight arm's length plus ``strut_clearance`` until the strut's travel time at the
    velocity limits plus ``strut_hold_margin`` (:class:`FallProblem` ``shoulder_hold``).

    Returns:
        The strut motion, or None if not tried, infeasible, or (``auto``) not carried.
    """
    meta, ratio_max = motion.metadata, config.arm_max_torque_ratio
    if config.arm_strategy == "swing" or meta["strut_torque_ratio"] <= ratio_max:
        return None
    if config.arm_strategy == "auto" and meta["swing_torque_ratio"] <= ratio_max:
        return None
    height = strut_length(wmap.robot) + config.strut_clearance
    hold = float(meta["strut_travel_s"]) + config.strut_hold_margin
    result = optimize_fall(fall_problem(wmap, config, (height, hold)))
    if not result.feasible:
        return None
    extra = {
        "two_phase": _events_dict(result),
        "unconstrained_two_phase": metadata.get("two_phase"),
        "unconstrained_torque_ratios": [meta["swing_torque_ratio"], meta["strut_torque_ratio"]],
        "shoulder_hold": [height, hold],
    }
    forced = replace(config, arm_strategy="strut")
    strut = map_to_whole_body(wmap, result.simulation, forced, {**metadata, **extra})
    if config.arm_strategy == "auto" and strut.metadata["strut_torque_ratio"] > ratio_max:
        return None
    return strut


def cache_dir() -> Path:
    """Folder for generated protective motions (``$WBCOMP_CACHE_DIR`` or ``~/.cache/wbcomp``)."""
    override = os.environ.get("WBCOMP_CACHE_DIR")
    return Path(override) if override else Path.home() / ".cache" / "wbcomp"


def packaged_path(robot_name: str) -> Path:
    """Path of the committed data file for a robot."""
    return DATA_DIR / f"protective_motion_{robot_name}.npz"


def load_protective_motion(
    robot: Any,
    config: ProtectiveMotionConfig | None = None,
    *,
    directory: str | Path | None = None,
    regenerate: bool = False,
) -> ProtectiveMotion:
    """The protective motion of ``robot`` for ``config``, from a cache file or generated.

    Args:
        robot: the :class:`wbcomp.Robot`.
        config: configuration (defaults if None).
        directory: cache folder for generated files (default :func:`cache_dir`).
        regenerate: ignore existing files.

    Returns:
        The motion whose ``metadata["settings_hash"]`` matches the current settings.
    """
    config = config or ProtectiveMotionConfig()
    digest = settings_hash(robot, config)
    folder = Path(directory) if directory is not None else cache_dir()
    cached = folder / f"protective_motion_{robot.name}_{digest[:16]}.npz"
    if not regenerate:
        for path in (packaged_path(robot.name), cached):
            if path.is_file():
                motion = ProtectiveMotion.load(path)
                if motion.metadata.get("settings_hash") == digest:
                    return motion
    motion, _ = generate(robot, config)
    motion.save(cached)
    return motion


def main(robot_name: str = "bhr6p") -> None:  # pragma: no cover - maintenance entry point
    """Regenerate the committed data file of a robot with the default configuration."""
    from ..robot import load_robot

    robot = load_robot(robot_name)
    motion, comparison = generate(robot)
    motion.save(packaged_path(robot.name))
    two, one = comparison.two_phase.simulation.events, comparison.single.simulation.events
    print(f"wrote {packaged_path(robot.name)}")
    print(
        f"two-phase: knee {two.knee_time:.3f} s ({two.knee_force:.0f} N), chest "
        f"{two.chest_time:.3f} s, {two.chest_speed:.2f} m/s, {two.chest_force:.0f} N"
    )
    print(
        f"single:    chest {one.chest_time:.3f} s, {one.chest_speed:.2f} m/s, "
        f"{one.chest_force:.0f} N; reduction {100 * comparison.chest_force_reduction:.1f} %"
    )
    print(
        f"hands touch at {motion.hand_contact_time:.3f} s "
        f"(swing {motion.metadata['shoulder_forward_swing_rad']:.2f} rad)"
    )


if __name__ == "__main__":  # pragma: no cover
    main()
