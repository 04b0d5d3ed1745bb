"""Publish a local dataset to the Hugging Face Hub with LeRobot's ``push_to_hub`` and our dataset card.

Publishing only reads the local folder: whatever goes wrong (no token, offline mode, no network, no write access),
the local dataset stays as it was and the error names the cause.
"""

from __future__ import annotations

from pathlib import Path

import httpx
from huggingface_hub import constants as hf_constants
from huggingface_hub import get_token
from huggingface_hub.errors import HfHubHTTPError, OfflineModeIsEnabled
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from .card import card_kwargs
from .validate import validate_dataset


class PublishError(RuntimeError):
    """The dataset could not be published; the message says why. The local copy is untouched."""


def check_can_publish() -> None:
    """Fail early, before touching the network, when publishing cannot work.

    Raises:
        PublishError: offline mode is on, or no token is configured.
    """
    if hf_constants.is_offline_mode():
        raise PublishError(
            "HF_HUB_OFFLINE is set, so nothing can be uploaded. Unset HF_HUB_OFFLINE (and connect to the "
            "network) to publish."
        )
    if get_token() is None:
        raise PublishError(
            "No Hugging Face token found. Log in with `hf auth login` or set HF_TOKEN to a token with write access."
        )


def push_dataset(
    repo_id: str,
    root: Path,
    *,
    private: bool = False,
    branch: str | None = None,
    validate: bool = True,
) -> str:
    """Upload the dataset at ``root`` as ``repo_id`` (with its card); returns the dataset's Hub URL.

    Raises:
        PublishError: the dataset is invalid, there is no token, offline mode is on, or the Hub refused or could
            not be reached.
    """
    root = Path(root)
    if validate:
        report = validate_dataset(root, check_videos=True)
        if not report.ok:
            raise PublishError("The local dataset is not valid, not publishing it:\n" + report.format())
    check_can_publish()
    dataset = LeRobotDataset(repo_id, root=root, video_backend="pyav")
    try:
        dataset.push_to_hub(
            branch=branch, private=private, upload_large_folder=False, **card_kwargs(root, repo_id)
        )
    except OfflineModeIsEnabled as err:
        raise PublishError(
            f"Offline mode is enabled ({err}); the local dataset at {root} is unchanged."
        ) from err
    except HfHubHTTPError as err:
        status = err.response.status_code if err.response is not None else None
        cause = {
            401: "the token is invalid",
            403: f"the token may not write to '{repo_id}'",
            404: f"the namespace of '{repo_id}' does not exist or is not yours",
        }.get(status, "the Hub refused the upload")
        raise PublishError(
            f"Publishing failed: {cause} (HTTP {status}: {err}). The local dataset at {root} is unchanged."
        ) from err
    except (httpx.TransportError, ConnectionError, OSError) as err:
        raise PublishError(
            f"Publishing failed: the Hub could not be reached ({type(err).__name__}: {err}). Check the network; "
            f"the local dataset at {root} is unchanged."
        ) from err
    return f"https://huggingface.co/datasets/{repo_id}"
