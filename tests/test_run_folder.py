"""A training's run folder exists after a training that finished, and not after one that raised."""

from __future__ import annotations

import pytest

from tamp_mj.errors import UsageError
from tamp_mj.rl.run_folder import run_folder


def test_a_training_that_raises_leaves_none_of_the_folders_it_made(tmp_path):
    folder = tmp_path / "runs" / "instance2_deterministic_ppo-jax_seed0"
    with pytest.raises(KeyboardInterrupt), run_folder(folder):
        assert folder.is_dir()
        raise KeyboardInterrupt
    assert not (tmp_path / "runs").exists() and tmp_path.is_dir()


def test_a_folder_that_existed_or_holds_a_file_is_kept(tmp_path):
    folder = tmp_path / "run"
    folder.mkdir()
    with pytest.raises(RuntimeError), run_folder(folder / "inner"):
        (folder / "inner" / "model.msgpack").write_bytes(b"x")
        raise RuntimeError("late")
    assert (folder / "inner" / "model.msgpack").is_file()


def test_a_training_that_finishes_keeps_its_folder(tmp_path):
    with run_folder(tmp_path / "a" / "b") as folder:
        pass
    assert folder.is_dir()


def test_a_folder_that_cannot_be_made_is_a_usage_error_naming_out(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(UsageError, match="out"), run_folder(tmp_path / "file" / "run"):
        pass
