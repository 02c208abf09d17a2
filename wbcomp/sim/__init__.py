"""Built-in simulator: a position-controlled humanoid on penalty contacts (Pinocchio)."""

from .actions import Action, ActionConfig, Hoist, HoistConfig, Push, PushConfig, make_action
from .contact import BodyContactConfig, ContactConfig, ContactModel
from .sensors import (
    ChannelFaults,
    DropoutWindow,
    EncoderFaults,
    FtFaults,
    ImuFaults,
    SensorModel,
    SensorsConfig,
)
from .servo import Servo, ServoConfig
from .simulator import ContactSimulator, SimConfig, resolve_frame
from .terrain import BoxConfig, RoughConfig, Terrain, TerrainConfig

__all__ = [
    "Action",
    "ActionConfig",
    "BodyContactConfig",
    "BoxConfig",
    "RoughConfig",
    "ChannelFaults",
    "ContactConfig",
    "ContactModel",
    "ContactSimulator",
    "DropoutWindow",
    "EncoderFaults",
    "FtFaults",
    "Hoist",
    "HoistConfig",
    "ImuFaults",
    "Push",
    "PushConfig",
    "SensorModel",
    "SensorsConfig",
    "Servo",
    "ServoConfig",
    "SimConfig",
    "Terrain",
    "TerrainConfig",
    "make_action",
    "resolve_frame",
]
