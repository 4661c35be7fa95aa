"""fbcl: feedback-based curriculum learning for robot collision avoidance.

Config (conf/) -> layouts -> world -> env -> collector/agent -> validation -> curriculum decision.
"""

import warnings

__version__ = "0.1.0"

# conf/hydra/launcher/{basic,joblib,ray}.yaml take the place of the plugins' configs of those names, which
# Hydra 1.3 reports in every process that composes one (joblib and Ray workers import fbcl too)
warnings.filterwarnings(
    "ignore",
    message=r"\s*'hydra/launcher/(basic|joblib|ray|submitit_local)' is validated against ConfigStore schema",
    category=UserWarning,
)
