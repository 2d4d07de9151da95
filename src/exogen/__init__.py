"""exogen: learn exoskeleton dynamics models and measure how they generalize across tasks."""

__version__ = "0.1.0"
