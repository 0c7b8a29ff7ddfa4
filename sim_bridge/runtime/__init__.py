"""The bridge's runtime: the socket-free engine (plant + autopilots + tracker on
one simulated clock), the UDP endpoints and the real-time / lockstep loop."""
