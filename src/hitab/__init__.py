"""hitab: Hierarchical Training of Agent Behaviors."""

__version__ = "0.1.0"
