"""`-o/--out`: only regular files are replaced; '-' and /dev/null are explicit; CSV and sidecar as a pair."""
import os
import stat

import pytest

RUN = ["run", "pendulum", "--t-end", "0.05"]


def one_line_error(code, err, text):
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("frictionctl: error: --out") and text in err, err


def test_old_pair_survives_when_the_sidecar_target_is_a_directory(cli, tmp_path):
    csv, side = tmp_path / "p.csv", tmp_path / "p.json"
    csv.write_text("old csv\n")
    side.mkdir()
    code, out, err = cli(*RUN, "-o", csv)
    one_line_error(code, err, "'" + str(side) + "' is a directory")
    assert out == ""  # nothing was computed: no summary
    assert csv.read_text() == "old csv\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.csv", "p.json"]


@pytest.mark.parametrize("target", ["adir", "adir/", "./", "."])
def test_directory_targets_are_refused(cli, tmp_path, target):
    (tmp_path / "adir").mkdir()
    code, out, err = cli(*RUN, "-o", tmp_path / target if target != "./" else str(tmp_path) + "/")
    one_line_error(code, err, "directory")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir"]
    assert list((tmp_path / "adir").iterdir()) == []


def test_empty_path_is_an_error(cli, tmp_path):
    code, _, err = cli(*RUN, "-o", "")
    one_line_error(code, err, "empty path")


def test_a_trace_named_like_its_sidecar_is_refused(cli, tmp_path):
    code, _, err = cli(*RUN, "-o", tmp_path / "run.json")
    one_line_error(code, err, "its own JSON sidecar")
    assert list(tmp_path.iterdir()) == []


def test_fifo_is_refused_not_replaced(cli, tmp_path):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    code, _, err = cli(*RUN, "-o", fifo)
    one_line_error(code, err, "not a regular file")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pipe.csv"]


def test_symlink_is_refused_not_replaced(cli, tmp_path):
    real, link = tmp_path / "real.csv", tmp_path / "link.csv"
    real.write_text("kept\n")
    link.symlink_to(real)
    code, _, err = cli(*RUN, "-o", link)
    one_line_error(code, err, "symbolic link")
    assert link.is_symlink() and real.read_text() == "kept\n"
    # a symlinked sidecar target is refused as well
    other = tmp_path / "other.json"
    other.symlink_to(real)
    code, _, err = cli(*RUN, "-o", tmp_path / "other.csv")
    one_line_error(code, err, "symbolic link")
    assert other.is_symlink() and not (tmp_path / "other.csv").exists()


def private_null_device(tmp_path):
    """A character device like /dev/null (1, 3) inside tmp_path, or None without the privilege."""
    dev = tmp_path / "nulldev"
    try:
        os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    except (PermissionError, OSError):
        return None
    return dev


@pytest.mark.parametrize("command", [RUN, ["curve", "lugre", "--points", "3"]], ids=["run", "curve"])
def test_device_nodes_are_refused_and_dev_null_discards(cli, tmp_path, command):
    dev = private_null_device(tmp_path)
    if dev is not None:
        code, _, err = cli(*command, "-o", dev)
        one_line_error(code, err, "not a regular file")
        assert stat.S_ISCHR(os.lstat(dev).st_mode)
    # Only once a private device node is known to survive is the real /dev/null put at risk:
    # run as root, the old code replaced it with a regular file (and wrote /dev/null.json).
    before = os.lstat("/dev/null")
    code, out, err = cli(*command, "-o", "/dev/null")
    assert code == 0, err
    after = os.lstat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev and after.st_ino == before.st_ino
    assert not os.path.exists("/dev/null.json")
    assert "v,F" not in out and "wrote" not in out + err
    if command is RUN:
        assert "pendulum: t_end = 0.05 s" in out


def test_dash_writes_csv_to_stdout_and_the_summary_to_stderr(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = cli(*RUN, "-o", "-")
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("t,x1,x2,")
    assert len(lines) == 1 + 51 and all(len(line.split(",")) == len(lines[0].split(",")) for line in lines)
    assert "pendulum: t_end = 0.05 s" in err
    assert list(tmp_path.iterdir()) == []  # no file called '-', no sidecar


def test_regular_files_are_replaced_as_a_pair(cli, tmp_path):
    csv, side = tmp_path / "p.csv", tmp_path / "p.json"
    csv.write_text("old csv\n")
    side.write_text("{}\n")
    code, out, err = cli(*RUN, "-o", csv)
    assert code == 0, err
    assert csv.read_text().startswith("t,x1,") and '"scenario": "pendulum"' in side.read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.csv", "p.json"]  # no temporaries


@pytest.mark.parametrize("target, text", [("-", None), ("", "empty path"), ("d", "directory")])
def test_curve_output_targets(cli, tmp_path, monkeypatch, target, text):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "d").mkdir()
    arg = str(tmp_path / target) if target == "d" else target
    code, out, err = cli("curve", "lugre", "--points", "3", "-o", arg)
    if text is None:
        assert code == 0, err
        assert out.splitlines()[0] == "v,F" and len(out.splitlines()) == 4
        assert sorted(p.name for p in tmp_path.iterdir()) == ["d"]
    else:
        one_line_error(code, err, text)


def test_python_writers_refuse_special_files_too(tmp_path):
    import frictionctl as fc

    tr = fc.run("pendulum", t_end=0.05)
    fifo, link, real = tmp_path / "pipe.csv", tmp_path / "link.csv", tmp_path / "real.csv"
    os.mkfifo(fifo)
    real.write_text("kept\n")
    link.symlink_to(real)
    for target, text in [(fifo, "not a regular file"), (link, "symbolic link"), (tmp_path, "directory")]:
        with pytest.raises(RuntimeError, match=text):
            tr.to_csv(target, sidecar=False)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and link.is_symlink() and real.read_text() == "kept\n"
    dev = private_null_device(tmp_path)
    if dev is not None:
        with pytest.raises(RuntimeError, match="not a regular file"):
            tr.to_csv(dev, sidecar=False)
        assert stat.S_ISCHR(os.lstat(dev).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["pipe.csv", "link.csv", "real.csv"] + (["nulldev"] if dev else []))
