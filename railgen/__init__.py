"""railgen: nonlinear rail vehicle lateral dynamics, derived symbolically and solved numerically."""
__version__ = "0.1.0"
