"""Sensor models: seeded noise, bias, spikes, dropout and delay, all off by default.

Four sensors are modelled: the two ankle force/torque sensors (``l_ft``, ``r_ft``; channels
``force`` [N] and ``torque`` [N·m]), the torso IMU (``imu``; channels ``orientation``
[rad, as a rotation vector applied in the IMU frame], ``angular_velocity`` [rad/s],
``linear_acceleration`` [m/s²]) and the joint encoders (``encoders``; channels
``position`` [rad], ``velocity`` [rad/s]). Per sample, in this order:

1. **delay**: the sensor reports the true reading of ``round(delay / dt)`` periods ago;
2. per channel: **bias** (constant offset), white Gaussian **noise** (``noise_std`` per
   component), and **spikes**: single-sample offsets of ``spike_magnitude`` on one
   component (``spike_axis``, or a random one) with a random sign, at the listed
   ``spike_times`` and/or at random with ``spike_rate`` [1/s];
3. **dropout** windows: the sensor reports NaN (``mode: nan``) or repeats its last good
   sample (``mode: stale``).

Every channel draws from its own random stream derived from the task seed, so switching
one fault on never changes the samples of another, and the same seed gives the same run.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Annotated, Literal

import numpy as np

from ..config import ConfigBase, NonNegative, Positive
from ..exceptions import ConfigError
from ..interfaces import ImuReading, Observation, Wrench, frozen_array

__all__ = [
    "ChannelFaults",
    "DropoutWindow",
    "EncoderFaults",
    "FtFaults",
    "ImuFaults",
    "SensorModel",
    "SensorsConfig",
    "rotation_from_vector",
]

NonNegFloat = Annotated[float, NonNegative]


@dataclass(frozen=True)
class ChannelFaults(ConfigBase):
    """Faults of one sensor channel (units of the channel).

    Attributes:
        noise_std: Standard deviation of white Gaussian noise, one value for every
            component or one per component.
        bias: Constant offset, one value for every component or one per component.
        spike_magnitude: Size of a spike (added to one component, random sign).
        spike_rate: [1/s] mean rate of random spikes.
        spike_times: [s] times of single-sample spikes.
        spike_axis: Component hit by spikes (``None``: random each time).
    """

    noise_std: NonNegFloat | tuple[NonNegFloat, ...] = 0.0
    bias: float | tuple[float, ...] = 0.0
    spike_magnitude: NonNegFloat = 0.0
    spike_rate: NonNegFloat = 0.0
    spike_times: tuple[NonNegFloat, ...] = ()
    spike_axis: Annotated[int, NonNegative] | None = None

    @property
    def enabled(self) -> bool:
        """Whether this channel changes the true reading at all."""
        return self != ChannelFaults()


@dataclass(frozen=True)
class DropoutWindow(ConfigBase):
    """A time window during which a sensor gives no valid data.

    Attributes:
        start: [s] beginning of the dropout.
        duration: [s] length of the dropout.
        mode: ``"nan"`` (report NaN) or ``"stale"`` (repeat the last good sample).
    """

    start: NonNegFloat = 0.0
    duration: Annotated[float, Positive] = 0.05
    mode: Literal["nan", "stale"] = "nan"


@dataclass(frozen=True)
class FtFaults(ConfigBase):
    """Faults of one ankle force/torque sensor.

    Attributes:
        force: Force channel [N].
        torque: Torque channel [N·m].
        dropout: Dropout windows.
        delay: [s] reporting delay (rounded to whole control periods).
    """

    force: ChannelFaults = field(default_factory=ChannelFaults)
    torque: ChannelFaults = field(default_factory=ChannelFaults)
    dropout: tuple[DropoutWindow, ...] = ()
    delay: NonNegFloat = 0.0


@dataclass(frozen=True)
class ImuFaults(ConfigBase):
    """Faults of the torso IMU.

    Attributes:
        orientation: Orientation channel [rad] (rotation vector in the IMU frame).
        angular_velocity: Gyroscope channel [rad/s].
        linear_acceleration: Accelerometer channel [m/s²].
        dropout: Dropout windows.
        delay: [s] reporting delay (rounded to whole control periods).
    """

    orientation: ChannelFaults = field(default_factory=ChannelFaults)
    angular_velocity: ChannelFaults = field(default_factory=ChannelFaults)
    linear_acceleration: ChannelFaults = field(default_factory=ChannelFaults)
    dropout: tuple[DropoutWindow, ...] = ()
    delay: NonNegFloat = 0.0


@dataclass(frozen=True)
class EncoderFaults(ConfigBase):
    """Faults of the joint encoders (all joints).

    Attributes:
        position: Position channel [rad].
        velocity: Velocity channel [rad/s].
        dropout: Dropout windows.
        delay: [s] reporting delay (rounded to whole control periods).
    """

    position: ChannelFaults = field(default_factory=ChannelFaults)
    velocity: ChannelFaults = field(default_factory=ChannelFaults)
    dropout: tuple[DropoutWindow, ...] = ()
    delay: NonNegFloat = 0.0


@dataclass(frozen=True)
class SensorsConfig(ConfigBase):
    """Faults of every sensor (default: perfect sensors).

    Attributes:
        l_ft: Left ankle F/T sensor.
        r_ft: Right ankle F/T sensor.
        imu: Torso IMU.
        encoders: Joint encoders.
    """

    l_ft: FtFaults = field(default_factory=FtFaults)
    r_ft: FtFaults = field(default_factory=FtFaults)
    imu: ImuFaults = field(default_factory=ImuFaults)
    encoders: EncoderFaults = field(default_factory=EncoderFaults)


def rotation_from_vector(w: np.ndarray) -> np.ndarray:
    """Rotation matrix ``exp([w]×)`` of a rotation vector ``w`` [rad] (Rodrigues)."""
    theta = float(np.sqrt(w @ w))
    k = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if theta < 1e-8:
        return np.eye(3) + k
    return np.eye(3) + (np.sin(theta) / theta) * k + ((1.0 - np.cos(theta)) / theta**2) * (k @ k)


def _per_component(value: float | tuple[float, ...], dim: int, path: str) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        return np.full(dim, float(arr[0]))
    if arr.size != dim:
        raise ConfigError(path, f"expected 1 or {dim} values, got {arr.size}")
    return arr


class _Channel:
    """Bias, noise and spikes of one channel."""

    def __init__(
        self, faults: ChannelFaults, dim: int, dt: float, seed: Sequence[int], path: str
    ) -> None:
        self.dim = dim
        self.enabled = faults.enabled
        self._std = _per_component(faults.noise_std, dim, f"{path}.noise_std")
        self._bias = _per_component(faults.bias, dim, f"{path}.bias")
        self._noisy = bool(np.any(self._std > 0))
        self._biased = bool(np.any(self._bias != 0))
        self._spike = faults.spike_magnitude
        self._p_spike = faults.spike_rate * dt
        self._spike_ticks = {round(t / dt) for t in faults.spike_times}
        self._dt = dt
        if faults.spike_axis is not None and faults.spike_axis >= dim:
            raise ConfigError(f"{path}.spike_axis", f"expected an integer in [0, {dim - 1}]")
        self._axis = faults.spike_axis
        self._rng = np.random.default_rng(list(seed))

    def offset(self, t: float) -> np.ndarray | None:
        """Offset to add to the true reading at time ``t`` (``None``: nothing)."""
        if not self.enabled:
            return None
        out = self._bias.copy()
        if self._noisy:
            out += self._std * self._rng.standard_normal(self.dim)
        if self._spike > 0.0:
            spike = round(t / self._dt) in self._spike_ticks
            if self._p_spike > 0.0 and self._rng.random() < self._p_spike:
                spike = True
            if spike:
                axis = self._axis if self._axis is not None else int(self._rng.integers(self.dim))
                out[axis] += self._spike if self._rng.random() < 0.5 else -self._spike
        return out


class _Sensor:
    """Delay, per-channel faults and dropout of one sensor."""

    def __init__(
        self,
        channels: list[_Channel],
        dropout: tuple[DropoutWindow, ...],
        delay: float,
        dt: float,
        rotation_channel: int | None = None,
    ) -> None:
        self.channels = channels
        self.dropout = dropout
        self.delay_steps = round(delay / dt)
        self.rotation_channel = rotation_channel
        self.enabled = bool(self.delay_steps or dropout or any(c.enabled for c in channels))
        self._buffer: deque[tuple[np.ndarray, ...]] = deque(maxlen=self.delay_steps + 1)
        self._last: tuple[np.ndarray, ...] | None = None

    def apply(self, t: float, reading: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
        if not self.enabled:
            return reading
        if not self._buffer:
            for _ in range(self.delay_steps):
                self._buffer.append(reading)
        self._buffer.append(reading)
        delayed = self._buffer[0]
        out = []
        for i, (channel, x) in enumerate(zip(self.channels, delayed, strict=True)):
            offset = channel.offset(t)
            if offset is None:
                out.append(x)
            elif i == self.rotation_channel:
                out.append(x @ rotation_from_vector(offset))
            else:
                out.append(x + offset)
        for window in self.dropout:
            if window.start <= t < window.start + window.duration:
                if window.mode == "stale" and self._last is not None:
                    return self._last
                return tuple(np.full_like(x, np.nan) for x in out)
        result = tuple(out)
        self._last = result
        return result


class SensorModel:
    """All sensors of the robot with their faults.

    Args:
        config: Faults of every sensor.
        dt: [s] control period (sampling period of every sensor).
        n_joints: Number of actuated joints (encoder channel size).
        seed: Seed of the random streams.
        path: Dotted path of ``config`` in the task file, for messages.
    """

    def __init__(
        self,
        config: SensorsConfig | None,
        dt: float,
        n_joints: int,
        seed: int = 0,
        path: str = "sensors",
    ) -> None:
        self.config = config if config is not None else SensorsConfig()
        c = self.config

        def chan(faults: ChannelFaults, dim: int, index: int, sub: str) -> _Channel:
            return _Channel(faults, dim, dt, (seed, index), f"{path}.{sub}")

        self.l_ft = _Sensor(
            [chan(c.l_ft.force, 3, 1, "l_ft.force"), chan(c.l_ft.torque, 3, 2, "l_ft.torque")],
            c.l_ft.dropout,
            c.l_ft.delay,
            dt,
        )
        self.r_ft = _Sensor(
            [chan(c.r_ft.force, 3, 3, "r_ft.force"), chan(c.r_ft.torque, 3, 4, "r_ft.torque")],
            c.r_ft.dropout,
            c.r_ft.delay,
            dt,
        )
        self.imu = _Sensor(
            [
                chan(c.imu.orientation, 3, 5, "imu.orientation"),
                chan(c.imu.angular_velocity, 3, 6, "imu.angular_velocity"),
                chan(c.imu.linear_acceleration, 3, 7, "imu.linear_acceleration"),
            ],
            c.imu.dropout,
            c.imu.delay,
            dt,
            rotation_channel=0,
        )
        self.encoders = _Sensor(
            [
                chan(c.encoders.position, n_joints, 8, "encoders.position"),
                chan(c.encoders.velocity, n_joints, 9, "encoders.velocity"),
            ],
            c.encoders.dropout,
            c.encoders.delay,
            dt,
        )
        self.enabled = any(s.enabled for s in (self.l_ft, self.r_ft, self.imu, self.encoders))

    def observe(
        self,
        t: float,
        q_joints: np.ndarray,
        v_joints: np.ndarray,
        ft: dict[str, tuple[np.ndarray, np.ndarray]],
        rot: np.ndarray,
        gyro: np.ndarray,
        specific: np.ndarray,
    ) -> Observation:
        """The true readings at ``t`` through the sensors (faults applied), copied read-only.

        Args:
            t: [s] time of the sample.
            q_joints: (n,) [rad] joint positions.
            v_joints: (n,) [rad/s] joint velocities.
            ft: ``"l_ft"``/``"r_ft"`` -> (force [N], torque [N·m]) in the sensor frames.
            rot: (3, 3) IMU orientation in the world.
            gyro: (3,) [rad/s] angular velocity in the IMU frame.
            specific: (3,) [m/s²] specific force in the IMU frame.
        """
        if self.enabled:
            lf = self.l_ft.apply(t, ft["l_ft"])
            rf = self.r_ft.apply(t, ft["r_ft"])
            rot, gyro, specific = self.imu.apply(t, (rot, gyro.copy(), specific))
            q_joints, v_joints = self.encoders.apply(t, (q_joints.copy(), v_joints.copy()))
            ft = {"l_ft": (lf[0], lf[1]), "r_ft": (rf[0], rf[1])}
        return Observation(
            t=t,
            q_joints=frozen_array(q_joints),
            v_joints=frozen_array(v_joints),
            ft={k: Wrench(frozen_array(f), frozen_array(m)) for k, (f, m) in ft.items()},
            imu=ImuReading(frozen_array(rot), frozen_array(gyro), frozen_array(specific)),
        )
