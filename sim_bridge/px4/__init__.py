"""Real PX4 SITL firmware in the loop: sim_bridge as PX4's external simulator.

PX4 SITL (airframe ``10016_none_iris``) instance i connects as a TCP client to port
4560 + i and runs in lockstep with the HIL_SENSOR stream it is sent: its clock is
their ``time_usec``. For every sensor message it answers one HIL_ACTUATOR_CONTROLS
with the same time, whose ``controls[0..3]`` are the rotors' normalized thrusts
(``../shared/reference/px4-sitl-1.16-hil/px4-sitl-1.16-hil-behaviour.md``).

- ``sensors``: IMU, magnetometer, barometer and GPS messages from the plant's state.
- ``hil_link``: the TCP server PX4 connects to, one per vehicle.
- ``sitl``: starting and stopping PX4 SITL instances from a build folder.
- ``loop``: the coupled physics stepped in lockstep with every instance.
"""
