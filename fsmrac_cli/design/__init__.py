"""Design family: gains computed from the config, never pasted.

- :mod:`.models`: plant matrices (2.7) and reference models by Ackermann (2.12), (3.5);
- :mod:`.mfc`: LQR model-following gain with cross term (2.18)-(2.30);
- :mod:`.lyapunov`: ``P`` of (3.9) for the adaptive laws;
- :mod:`.transfer`: MFC disturbance and noise transfer functions (2.38), (2.46).
"""
