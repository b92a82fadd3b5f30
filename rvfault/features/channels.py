"""Which channels the feature sets read, and the physical bandwidth of each (issue 22).

Every analog channel a dataset records is featurized by default (:func:`default_channels`),
plus one derived channel, the drive's view of the motor torque. What each channel can carry
is set by the sensor that reads it, not by the sampling rate alone:

=====================  ============  ===================================================
channel                bandwidth     where the limit comes from
=====================  ============  ===================================================
acc_housing_1, _2      AA cutoff     IEPE accelerometers are flat to ~10 kHz; the rig's
                                     anti-aliasing filter (``aa_fraction · fs``) limits
transmission_error     AA cutoff     angle difference of two encoders read every sample
input_speed            AA cutoff     input encoder, differentiated every sample
output_velocity        AA cutoff     output encoder, differentiated every sample
motor_torque           AA cutoff     an in-line torque flange between motor and reducer
                                     (strain-gauge flanges read to several kHz)
motor_current          AA cutoff     the drive's q-axis current as the rig samples it
                                     (profile datasets only)
drive_torque           500 Hz        derived: ``motor_torque`` as a robot controller sees
                                     the drive's current, see below
=====================  ============  ===================================================

``drive_torque``: a robot joint is watched through what its drive reports, the torque-
producing current, read by the controller once per interpolation cycle. A 1 ms cycle is the
common fieldbus rate (EtherCAT cycle of servo drives, the 1 kHz position/current interface of
collaborative robots), so a current sampled at 1 kHz holds 500 Hz at most; the drive
decimates its 8-16 kHz current samples to that rate through its own low-pass. rvfault models
this as a causal 4th-order Butterworth low-pass at :data:`DRIVE_BANDWIDTH_HZ` applied to the
whole ``motor_torque`` record (a drive filters continuously; the first ~5 ms carry the filter's
start-up), kept at the record's rate so that windows and bands stay those of every other
channel. Which fault survives the limit is what the benchmark measures (issue 22: in the
review only the sun-tooth crack did).

Feature sets and their channels (:func:`set_channels`): ``ci``, ``sb``, ``spec`` and ``tsa``
read every featurized channel (``tsa`` also the angle references: ``keyphase_input`` and
``output_angle``, :mod:`rvfault.features.synchronous`); ``env`` the housing accelerometers only
(envelope of the housing modes).

Examples
--------
>>> default_channels({"channels": ["acc_housing_1", "motor_torque", "keyphase_input"]})
('acc_housing_1', 'motor_torque', 'drive_torque')
>>> channel_bandwidth("drive_torque", 10240.0)[0]
500.0
"""

from __future__ import annotations

import numpy as np

__all__ = ["ANALOG_CHANNELS", "DERIVED_CHANNELS", "DRIVE_BANDWIDTH_HZ", "default_channels",
           "channel_bandwidth", "source_channel", "derive", "set_channels",
           "channel_summary"]

#: Analog channels featurized by default, in column order (those the dataset records).
ANALOG_CHANNELS = ("acc_housing_1", "acc_housing_2", "transmission_error", "motor_torque",
                   "input_speed", "output_velocity", "motor_current")
#: Bandwidth of the drive's torque estimate [Hz] (module docstring).
DRIVE_BANDWIDTH_HZ = 500.0
#: Derived channel -> the recorded channel it is computed from.
DERIVED_CHANNELS = {"drive_torque": "motor_torque"}

_REASON = {
    "acc_housing_1": "IEPE accelerometer (flat to ~10 kHz); the rig's anti-aliasing filter",
    "acc_housing_2": "IEPE accelerometer (flat to ~10 kHz); the rig's anti-aliasing filter",
    "transmission_error": "two encoders read every sample; the anti-aliasing filter",
    "input_speed": "input encoder differentiated every sample; the anti-aliasing filter",
    "output_velocity": "output encoder differentiated every sample; the anti-aliasing filter",
    "motor_torque": "in-line torque flange (reads several kHz); the anti-aliasing filter",
    "motor_current": "the drive's q-axis current as the rig samples it; the anti-aliasing "
                     "filter",
    "drive_torque": "the drive's current read by the robot controller every 1 ms (500 Hz "
                    "Nyquist): causal 4th-order Butterworth at 500 Hz of motor_torque",
}


def default_channels(manifest: dict) -> tuple:
    """Every analog channel of :data:`ANALOG_CHANNELS` the dataset records, then each derived
    channel whose source it records."""
    rec = set(manifest.get("channels", []))
    out = [c for c in ANALOG_CHANNELS if c in rec]
    out += [d for d, src in DERIVED_CHANNELS.items() if src in rec]
    return tuple(out)


def source_channel(channel: str) -> str:
    """The recorded channel a (derived or recorded) channel is read from."""
    return DERIVED_CHANNELS.get(channel, channel)


def channel_bandwidth(channel: str, fs: float, aa_fraction: float | None = None) -> tuple:
    """``(bandwidth [Hz], where the limit comes from)`` of a featurized channel at ``fs``."""
    if channel == "drive_torque":
        return DRIVE_BANDWIDTH_HZ, _REASON[channel]
    if aa_fraction is None:
        from ..rig.sensors import SensorSetup

        aa_fraction = SensorSetup(fs=float(fs)).aa_fraction
    return float(aa_fraction) * float(fs), _REASON.get(channel, "the anti-aliasing filter")


def derive(channel: str, x, fs: float) -> np.ndarray:
    """The samples of ``channel`` from those of its source (records along the last axis)."""
    x = np.asarray(x, dtype=np.float64)
    if channel not in DERIVED_CHANNELS:
        return x
    from scipy.signal import butter, sosfilt

    sos = butter(4, DRIVE_BANDWIDTH_HZ, fs=float(fs), output="sos")
    return sosfilt(sos, x, axis=-1)


def set_channels(set_: str, channels) -> tuple:
    """The channels among ``channels`` that feature set ``set_`` reads."""
    if set_ == "env":
        from .envelope import is_envelope_channel

        return tuple(c for c in channels if is_envelope_channel(c))
    return tuple(channels)


def channel_summary(manifest: dict, channels=None, sets=None) -> dict:
    """For ``describe``: per featurized channel its bandwidth and why; per feature set the
    channels it assumes (and the angle references of ``tsa``)."""
    from .schema import FEATURE_SETS

    fs = float(manifest.get("fs_hz") or manifest.get("fs") or 0.0) or None
    channels = default_channels(manifest) if channels is None else tuple(channels)
    sets = FEATURE_SETS if sets is None else tuple(sets)
    bw = {}
    for c in channels:
        hz, why = channel_bandwidth(c, fs) if fs else (None, _REASON.get(c, ""))
        bw[c] = {"bandwidth_hz": hz, "limit": why, "source": source_channel(c)}
    per_set = {s: list(set_channels(s, channels)) for s in sets}
    refs = [c for c in ("keyphase_input", "output_angle") if c in manifest.get("channels", [])]
    return {"channels": bw, "sets": per_set, "tsa_references": refs}
