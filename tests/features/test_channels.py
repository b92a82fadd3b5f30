"""Every recorded channel featurized by default, with its bandwidth (issue 22)."""

import numpy as np
import scipy.signal as sig

from rvfault.features.channels import (DRIVE_BANDWIDTH_HZ, channel_bandwidth, channel_summary,
                                       default_channels, derive)


def test_default_channels_are_every_recorded_analog_channel_and_the_drive_view():
    man = {"channels": ["acc_housing_1", "acc_housing_2", "output_angle", "output_velocity",
                        "transmission_error", "input_speed", "motor_torque",
                        "keyphase_output", "keyphase_input"]}
    assert default_channels(man) == ("acc_housing_1", "acc_housing_2", "transmission_error",
                                     "motor_torque", "input_speed", "output_velocity",
                                     "drive_torque")
    assert default_channels({"channels": ["acc_housing_1"]}) == ("acc_housing_1",)


def test_bandwidths():
    # the rig's anti-aliasing cutoff is 0.4 fs (SensorSetup.aa_fraction)
    assert channel_bandwidth("acc_housing_1", 10240.0)[0] == 0.4 * 10240.0
    hz, why = channel_bandwidth("drive_torque", 10240.0)
    assert hz == DRIVE_BANDWIDTH_HZ == 500.0 and "1 ms" in why


def test_drive_torque_is_band_limited_at_500_hz():
    # 4th-order Butterworth: -3 dB at 500 Hz, 24 dB/octave above, so 2 kHz (two octaves) is
    # 48 dB down (80 log10(4)); 50 Hz passes within 1e-4 dB. Measured on the steady state of
    # unit sinusoids (the first 0.5 s, the filter's start-up, dropped).
    fs = 10240.0
    t = np.arange(int(2 * fs)) / fs
    gain = {}
    for f in (50.0, 500.0, 2000.0):
        y = derive("drive_torque", np.sin(2 * np.pi * f * t), fs)[int(0.5 * fs):]
        gain[f] = 20 * np.log10(np.sqrt(2) * y.std())
    assert abs(gain[50.0]) < 1e-3
    assert abs(gain[500.0] + 3.01) < 0.05
    assert gain[2000.0] < -45.0
    w, h = sig.sosfreqz(sig.butter(4, 500.0, fs=fs, output="sos"), [2000.0], fs=fs)
    assert abs(20 * np.log10(abs(h[0])) - gain[2000.0]) < 0.2
    x = np.random.default_rng(0).standard_normal(100)
    np.testing.assert_array_equal(derive("motor_torque", x, fs), x)   # recorded: untouched


def test_channel_summary_names_the_channels_of_each_set():
    man = {"channels": ["acc_housing_1", "motor_torque", "keyphase_input", "output_angle"],
           "fs_hz": 10240.0}
    s = channel_summary(man)
    assert s["sets"]["env"] == ["acc_housing_1"]
    assert s["sets"]["tsa"] == ["acc_housing_1", "motor_torque", "drive_torque"]
    assert s["tsa_references"] == ["keyphase_input", "output_angle"]
    assert s["channels"]["drive_torque"]["source"] == "motor_torque"
