python: 3.11.7
gym_libration: 0.3.0
stable_baselines3: 2.9.2
torch: 2.13.0+cpu
gymnasium: 1.4.0
numpy: 2.4.6
numba: 0.68.1
