"""Config plumbing shared by every stage: where configs live, schema registration, safe instantiation."""

from vla.config.compose import compose_stage
from vla.config.paths import CONFIG_DIR, repo_root
from vla.config.structured import save_config, to_object

__all__ = ["CONFIG_DIR", "compose_stage", "repo_root", "to_object", "save_config"]
