"""fbcl: feedback-based curriculum learning for robot collision avoidance.

Config (conf/) -> layouts -> world -> env -> collector/agent -> validation -> curriculum decision.
"""

__version__ = "0.1.0"
