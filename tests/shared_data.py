"""Where the tests read the shared measured logs from: ``$VELOCE_PIN_SHARED_DATA``, else ``../shared/data`` beside
the repository (the logs are never copied into it; tests that need one skip where it is absent)."""
import os
from pathlib import Path


def shared_data(name: str) -> Path:
    """The folder ``name`` of the shared data (it may not exist)."""
    env = os.environ.get("VELOCE_PIN_SHARED_DATA")
    base = Path(env) if env else Path(__file__).resolve().parents[1].parent / "shared" / "data"
    return base / name
