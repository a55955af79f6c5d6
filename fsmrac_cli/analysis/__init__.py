"""Analysis the thesis does by hand: MFC frequency responses (2.38), (2.46),
sampled-loop stability, the linearised adaptive loops, Lyapunov bounds (4.32),
(4.33), the empirical disturbance rejection of section 4.5 and the Fourier
approximation study of Figures 4.2 and 4.3."""
