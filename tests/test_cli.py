import subprocess
import sys

from arkit.cli import main


def test_demo_prints_aic_table(capsys):
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    for word in ("levinson", "lsq", "burg", "AIC"):
        assert word in out


def test_no_command_is_usage_error(capsys):
    assert main([]) == 2


def test_bad_channel_is_data_error(capsys):
    assert main(["demo", "--channel", "Nope"]) == 1
    assert "unknown channel" in capsys.readouterr().err


def test_console_script_help():
    out = subprocess.run([sys.executable, "-m", "arkit.cli", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "demo" in out.stdout
