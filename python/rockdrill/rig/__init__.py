"""Test-rig recordings: read them, analyse their blows, compare with the model, calibrate."""

from .analysis import Settings, analyze, impacts, velocity
from .readers import FORMATS, read
from .recording import ChannelMap, ChannelSpec, Recording

__all__ = ["FORMATS", "ChannelMap", "ChannelSpec", "Recording", "Settings", "analyze", "impacts", "read", "velocity"]
