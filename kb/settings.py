"""The one settings object of episodic-kb, read from ``KB_`` environment variables.

Build it at the edge (CLI, server, tests) and pass it down; library code never
reads ``os.environ`` itself.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

from pydantic import Field, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

__all__ = ["Settings"]


class Settings(BaseSettings):
    """Configuration; every field maps to ``KB_<FIELD>`` (e.g. ``KB_DATA_DIR``)."""

    model_config = SettingsConfigDict(env_prefix="KB_", env_file=".env", extra="ignore")

    data_dir: Path = Field(Path("./kb-data"), description="Where the memory persists (episodes, poses, Prolog cache).")
    mongo_uri: Optional[str] = Field(None, description="MongoDB URI: the database is the system of record (catalog, "
                                      "triples, poses, files, models) and data_dir a cache; unset = all in data_dir.")
    mongo_db: str = Field("episodic_kb", description="MongoDB database name when mongo_uri is set.")
    mongo_pose_cache_mb: int = Field(256, gt=0, description="Megabytes of pose buckets one process keeps from "
                                                            "MongoDB (least recently used dropped first).")
    watch_interval: float = Field(1.0, gt=0, description="Seconds between a service's checks for commits of "
                                                         "other processes (its Prolog mirror follows them).")
    api_token: Optional[str] = Field(None, description="Bearer token for write endpoints; generated on first start if unset.")
    query_time_limit: float = Field(5.0, gt=0, description="Seconds a user query may run.")
    query_inference_limit: int = Field(100_000_000, gt=0, description="Inferences a user query may use.")
    query_max_solutions: int = Field(10_000, gt=0, description="Most solutions one query returns.")
    query_max_answer_bytes: int = Field(1_000_000, gt=0, description="Longest JSON of one binding; longer ones are cut with a marker.")
    query_time_slice: float = Field(0.1, gt=0, description="Seconds a user query's page runs at normal priority; "
                                     "past them it is throttled (queries/query_throttle.pl), so heavy queries yield to others")
    query_fair_share: float = Field(0.25, gt=0, description="Cores one client's queries may use at normal priority "
                                    "(CPU, plus the time its pages ran throttled, averaged with a 2 s half-life); past it its "
                                    "pages start throttled")
    query_stack_limit: int = Field(256 << 20, gt=0, description="Bytes of stack a user query's Prolog thread may use "
                                                                "(a larger term is a 408 stack_limit).")
    sparql_workers: int = Field(1, gt=0, description="Processes answering /api/sparql, each with its own store "
                                                     "(a query over its time limit stops by ending its process).")
    max_open_queries_per_client: int = Field(8, gt=0, description="Open (paged) queries one client may hold.")
    max_running_queries_per_client: int = Field(2, gt=0, description="Pages of one client computed at once; "
                                                                     "more wait their turn.")
    query_idle_timeout: float = Field(600.0, gt=0, description="Seconds after which an idle open query is closed.")
    max_upload_bytes: int = Field(1 << 30, gt=0, description="Largest upload of VR log files accepted.")
    host: str = Field("127.0.0.1", description="Address `kb serve` binds to.")
    port: int = Field(8000, description="Port `kb serve` listens on.")
    contact_lookback: float = Field(0.1, ge=0, description="Seconds a contact may end before a grasp starts and still count.")
    native_poses: bool = Field(True, description="Answer actor_pose/4 in C when queries/native is built (make native); "
                                                 "off with mongo_uri (the lookups read buckets through the bounded cache).")
    progress: bool = Field(True, description="Show progress bars on large files.")
    models_dir: Optional[Path] = Field(None, description="Where `kb learn` stores the learned models and the learned "
                                                         "source reads them; unset = <data_dir>/models.")

    @model_validator(mode="after")
    def _poses_from_buckets(self) -> "Settings":
        # The C lookups need every sample in RAM; over MongoDB the bounded bucket cache answers.
        if self.mongo_uri:
            self.native_poses = False
        return self

    @property
    def models_path(self) -> Path:
        """The learned models' directory."""
        return self.models_dir if self.models_dir is not None else Path(self.data_dir) / "models"
