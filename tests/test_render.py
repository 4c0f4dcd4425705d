"""The renderer: frames from the simulator state."""
import pickle

import numpy as np
import pytest

from terminal_entry.envs.physics import layout as Lo
from terminal_entry.envs.physics.contact import compliant_sample
from terminal_entry.envs.physics.pack import initial_state, pack
from terminal_entry.envs.physics.params import load_scenario
from terminal_entry.envs.render import Renderer


def _state(phi1=0.0, phiT=0.0):
    y = np.zeros(Lo.S_SIZE)
    y[Lo.S_PHI] = phi1
    y[Lo.S_PHIT] = phiT
    return y


@pytest.fixture(scope="module")
def renderer():
    r = Renderer(load_scenario())
    yield r
    r.close()


def test_frame_shape_dtype_and_not_blank(renderer):
    s = renderer.scenario
    renderer.reset(0.0, initial_state(s))
    f = renderer.frame()
    assert f.shape == (480, 640, 3) and f.dtype == np.uint8 and f.flags.c_contiguous
    assert (f < 250).any(axis=2).mean() > 0.02          # drawn on, not a white page
    assert len(np.unique(f.reshape(-1, 3), axis=0)) > 20


@pytest.mark.parametrize("size", [(333, 217), (800, 600), (64, 48)])
def test_frame_size(size):
    r = Renderer(None, width=size[0], height=size[1])
    r.reset(0.0, _state())
    f = r.frame()
    assert f.shape == (size[1], size[0], 3)
    r.close()


def test_frame_changes_with_the_state(renderer):
    s = renderer.scenario
    p = pack(s)
    cs = np.zeros(Lo.C_SIZE)
    renderer.reset(0.0, _state(0.1))
    f0 = renderer.frame().copy()
    y = _state(0.1, 0.0)
    compliant_sample(p, 1.0, y, cs)
    renderer.update(1.0, y, cs, 5000.0)
    f1 = renderer.frame().copy()
    assert (f0 != f1).any()
    y2 = _state(0.1, 0.02)      # only the trumpet turns
    renderer.update(1.0, y2, cs, 5000.0)
    f2 = renderer.frame().copy()
    assert (f2 != f1).any()
    renderer.update(1.0, y2, cs, 60000.0)   # only the damper text changes
    f3 = renderer.frame()
    diff = (f3 != f2).any(axis=2)
    assert diff.any() and diff[: int(0.08 * 480)].sum() == diff.sum()   # in the text line at the top
    # a large contact force rescales the trace
    cs2 = cs.copy()
    cs2[Lo.C_FN] = 1e5
    renderer.update(1.1, y2, cs2, 60000.0)
    assert (renderer.frame() != f3).any()
    # a new episode clears the path
    renderer.reset(0.0, _state(0.1))
    assert (renderer.frame() == f0).all()


def test_a_run_through_the_simulator_and_new_scenarios(renderer):
    s = load_scenario(None, {"vehicle.sheave.radius": 0.01, "trumpet.profile.shape": "spline"})
    p = pack(s)
    y = initial_state(s)
    cs = np.zeros(Lo.C_SIZE)
    renderer.reset(0.0, y, scenario=s)
    from terminal_entry.envs.physics.run import simulate
    c = simulate(s).columns
    for i in range(0, len(c["t"]), 50):
        y = _state(c["phi_1"][i], c["phi_T"][i])
        y[Lo.S_PHI + 1] = c["phi_2"][i]
        compliant_sample(p, c["t"][i], y, cs)
        renderer.update(c["t"][i], y, cs, c["d"][i])
    f = renderer.frame()
    assert f.shape == (480, 640, 3)
    renderer.reset(0.0, initial_state(load_scenario()), scenario=load_scenario())


def test_pickle_renderer():
    r = Renderer(None, width=320, height=240)
    r.reset(0.0, _state(0.05))
    r.update(0.5, _state(0.05, 0.01), None, 1000.0)
    f = r.frame()
    r2 = pickle.loads(pickle.dumps(r))
    assert (r2.frame() == f).all()
    r.close()
    r2.close()


def test_show_without_a_display_is_harmless(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    r = Renderer(None, width=160, height=120)
    r.reset(0.0, _state())
    if __import__("sys").platform not in ("darwin", "win32"):
        assert r.show(r.frame()) is False
    r.close()
    r.close()


def test_human_mode_without_a_display_warns_once(monkeypatch):
    import warnings
    import gymnasium
    import terminal_entry  # noqa: F401  (registers TerminalEntry-v0)
    if __import__("sys").platform in ("darwin", "win32"):
        pytest.skip("a display is assumed there")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    env = gymnasium.make("TerminalEntry-v0", render_mode="human").unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env.reset(seed=0)
        for _ in range(3):
            env.step(env.action_space.sample())
        env.render()
    said = [w for w in caught if "render_mode='human'" in str(w.message)]
    assert len(said) == 1 and "rgb_array" in str(said[0].message)
    env.close()


def test_bad_size():
    with pytest.raises(ValueError):
        Renderer(None, width=0)


def test_env_rgb_array_frames():
    import gymnasium
    import terminal_entry  # noqa: F401  (registers TerminalEntry-v0)
    env = gymnasium.make("TerminalEntry-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frames = [env.render()]
    for _ in range(5):
        env.step(env.action_space.sample())
        frames.append(env.render())
    env.close()
    for f in frames:
        assert isinstance(f, np.ndarray) and f.dtype == np.uint8 and f.ndim == 3 and f.shape[2] == 3
    assert (frames[0] != frames[-1]).any()


def test_record_video(tmp_path):
    import gymnasium
    from gymnasium.wrappers import RecordVideo
    import terminal_entry  # noqa: F401
    env = RecordVideo(gymnasium.make("TerminalEntry-v0", render_mode="rgb_array"), str(tmp_path / "videos"),
                      episode_trigger=lambda i: True, disable_logger=True)
    env.reset(seed=0)
    for _ in range(20):
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            break
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 1000
