"""heartpump solver: periodic FFT immersed-boundary Navier-Stokes with FitzHugh-Nagumo muscles."""
__version__ = "0.1.0"
