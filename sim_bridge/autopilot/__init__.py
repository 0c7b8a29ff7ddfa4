"""Emulated PX4 autopilots: offboard rules, modes, failsafes, rate loop."""
