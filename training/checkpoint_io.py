"""Reading a run's checkpoints without running code from them.

A checkpoint (``training.train.save_checkpoint``) is pickles: ``state.pkl``
(the native vector environment, monitor, VecNormalize, generator states,
callback state), ``replay_buffer.pkl`` and SB3's ``model.zip``, whose
``data`` holds cloudpickled entries. ``--resume`` reads them with
:class:`CheckpointUnpickler`, which resolves only the globals a checkpoint
of this project is made of (:data:`ALLOWED`: NumPy arrays and generators,
SB3's data classes; and any class of ``terminal_entry.envs``, whose
instances are the environment's state); any other global (``os.system``,
``builtins.eval``, ``torch.load`` behind ``torch.storage._load_from_bytes``,
a cloudpickled function) is refused. The archive's schedules, the one kind
of entry that is code (a ``lin_X`` learning rate is a function), are rebuilt
from the run's own ``config.yml`` instead of read. A checkpoint written
before this reader (a torch tensor in its generator state) is refused.
"""
from __future__ import annotations

import base64
import inspect
import io
import json
import pickle
import zipfile

ALLOWED = {
    ("collections", "OrderedDict"), ("collections", "deque"),
    ("numpy", "dtype"), ("numpy", "ndarray"), ("numpy", "float32"), ("numpy", "float64"),
    ("numpy._core.multiarray", "_reconstruct"), ("numpy._core.multiarray", "scalar"),
    ("numpy.core.multiarray", "_reconstruct"), ("numpy.core.multiarray", "scalar"),
    ("numpy._core.numeric", "_frombuffer"), ("numpy.core.numeric", "_frombuffer"),
    ("numpy.random._pcg64", "PCG64"), ("numpy.random._mt19937", "MT19937"),
    ("numpy.random._pickle", "__bit_generator_ctor"), ("numpy.random._pickle", "__generator_ctor"),
    ("numpy.random._pickle", "__randomstate_ctor"), ("numpy.random.mtrand", "RandomState"),
    ("numpy.random.bit_generator", "SeedSequence"), ("numpy.random.bit_generator", "__pyx_unpickle_SeedSequence"),
    ("gymnasium.spaces.box", "Box"), ("gymnasium.vector.vector_env", "AutoresetMode"),
    ("torch", "device"), ("torch.optim.rmsprop", "RMSprop"), ("torch.optim.adam", "Adam"),
    ("stable_baselines3.common.buffers", "ReplayBuffer"), ("stable_baselines3.common.buffers", "RolloutBuffer"),
    ("stable_baselines3.common.noise", "NormalActionNoise"),
    ("stable_baselines3.common.noise", "OrnsteinUhlenbeckActionNoise"),
    ("stable_baselines3.common.noise", "VectorizedActionNoise"),
    ("stable_baselines3.common.policies", "ActorCriticPolicy"),
    ("stable_baselines3.sac.policies", "SACPolicy"), ("stable_baselines3.td3.policies", "TD3Policy"),
    ("stable_baselines3.common.running_mean_std", "RunningMeanStd"),
    ("stable_baselines3.common.type_aliases", "TrainFreq"),
    ("stable_baselines3.common.type_aliases", "TrainFrequencyUnit"),
    ("stable_baselines3.common.vec_env.vec_normalize", "VecNormalize"),
    ("terminal_entry.envs.core", "EnvCore"), ("terminal_entry.envs.physics.params", "Scenario"),
    ("terminal_entry.envs.scenarios", "ScenarioDistribution"),
    ("terminal_entry.envs.vector", "SB3VecEnv"), ("terminal_entry.envs.vector", "TerminalEntryVectorEnv"),
}
SCHEDULES = ("learning_rate", "lr_schedule", "clip_range", "clip_range_vf")


PROJECT_DATA = "terminal_entry.envs."   # the environment's classes (not functions): its state is data


class CheckpointUnpickler(pickle.Unpickler):
    def find_class(self, module, name):
        if (module, name) in ALLOWED:
            return super().find_class(module, name)
        if module.startswith(PROJECT_DATA) and "." not in name:
            found = super().find_class(module, name)
            if isinstance(found, type) and not issubclass(found, BaseException):
                return found
        raise pickle.UnpicklingError(f"{module}.{name} is not part of a checkpoint of this project")


def loads(blob: bytes):
    return CheckpointUnpickler(io.BytesIO(blob)).load()


def _schedules(cls, algo_kwargs) -> dict:
    """The schedules as training built them: the config's, else the algorithm's defaults."""
    from stable_baselines3.common.utils import FloatSchedule
    defaults = inspect.signature(cls.__init__).parameters
    out = {k: algo_kwargs[k] if k in algo_kwargs else defaults[k].default
           for k in ("learning_rate", "clip_range", "clip_range_vf") if k in defaults}
    out["lr_schedule"] = FloatSchedule(out["learning_rate"])     # _setup_model rebuilds it from learning_rate
    return out


def load_model(cls, path, algo_kwargs, **kwargs):
    """``cls.load(path, **kwargs)`` with every pickled entry of the archive's
    ``data`` given as a custom object: unpickled here by :func:`loads`, the
    schedules rebuilt (``algo_kwargs``: ``training.train.algorithm_kwargs``)."""
    with zipfile.ZipFile(path) as z:
        data = json.loads(z.read("data"))
    sched = _schedules(cls, algo_kwargs)
    custom = {}
    for k, v in data.items():
        if isinstance(v, dict) and ":serialized:" in v:
            custom[k] = sched[k] if k in SCHEDULES else loads(base64.b64decode(v[":serialized:"]))
    return cls.load(path, custom_objects=custom, **kwargs)


def load_replay_buffer(model, path) -> None:
    """SB3's ``load_replay_buffer`` through :func:`loads`."""
    from stable_baselines3.common.buffers import ReplayBuffer
    with open(path, "rb") as f:
        buf = loads(f.read())
    if not isinstance(buf, ReplayBuffer):
        raise pickle.UnpicklingError("the replay buffer file holds no ReplayBuffer")
    buf.device = model.device
    model.replay_buffer = buf


def read_checkpoint(ckpt) -> dict:
    """The state of checkpoint folder ``ckpt``, after every pickle in it
    (state, environment, statistics, replay buffer, the archive's entries)
    was read through :func:`loads`; any refusal or corruption is one
    ``ScenarioError`` on ``--resume`` (exit 2) before anything is built."""
    from pathlib import Path

    from terminal_entry.envs.physics.params import ScenarioError
    ckpt = Path(ckpt)
    try:
        state = loads((ckpt / "state.pkl").read_bytes())
        for k in ("sb3_vecenv", "vecnormalize"):
            if state.get(k) is not None:
                loads(state[k])
        if (ckpt / "replay_buffer.pkl").is_file():
            loads((ckpt / "replay_buffer.pkl").read_bytes())
        with zipfile.ZipFile(ckpt / "model.zip") as z:
            data = json.loads(z.read("data"))
        for k, v in data.items():
            if isinstance(v, dict) and ":serialized:" in v and k not in SCHEDULES:
                loads(base64.b64decode(v[":serialized:"]))
    except (pickle.UnpicklingError, EOFError, ValueError, KeyError, TypeError, AttributeError, IndexError,
            MemoryError, RecursionError, OSError, zipfile.BadZipFile) as e:
        raise ScenarioError("--resume", f"cannot read checkpoint {ckpt.name} ({type(e).__name__}: "
                                        f"{' '.join(str(e).split())[:160]})") from None
    if not isinstance(state, dict):
        raise ScenarioError("--resume", f"cannot read checkpoint {ckpt.name} (its state is not a mapping)")
    return state
