"""Entry point for LeRobot's plugin discovery.

LeRobot imports every installed distribution whose name starts with ``lerobot_policy_`` by that exact name
(lerobot.utils.import_utils.register_third_party_plugins). Importing the real package registers the ``parkformer``
policy type and the ``parking`` env type.
"""

import lerobot_parkformer  # noqa: F401
