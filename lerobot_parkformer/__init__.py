"""ParkFormer for LeRobot: policy, processors and the LeRobot env config of the parking world.

Importing this package registers the ``parkformer`` policy type with LeRobot (and, once present, the ``parking``
env type from ``env_config``).
"""

from . import configuration_parkformer, modeling_parkformer, processor_parkformer  # noqa: F401
from .configuration_parkformer import ParkformerConfig
from .modeling_parkformer import ParkformerPolicy
from .processor_parkformer import make_parkformer_pre_post_processors

try:
    from . import env_config  # noqa: F401
except ModuleNotFoundError as err:
    # Only tolerate the module itself being absent; an import error inside it must surface.
    if err.name != f"{__name__}.env_config":
        raise

__all__ = ["ParkformerConfig", "ParkformerPolicy", "make_parkformer_pre_post_processors"]
