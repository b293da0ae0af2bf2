"""The transforms as a library: H-MCDM fusion on a gymnasium env through TorchRL's GymEnv."""

from __future__ import annotations

import torch
from torchrl.collectors import Collector
from torchrl.envs import Compose, GymEnv, SerialEnv, TransformedEnv

from hmrl.human import OperatorCommand
from hmrl.transforms import HMCDMFusion, HumanInput, MachineWeight, executed_action_postproc


class SteadyHand:
    """A user's own operator: full torque against the swing, every other step."""

    def bind(self, env) -> None:
        self.t = 0

    def reset(self, robots) -> None:
        pass

    def command(self, td, machine_action, w_m) -> OperatorCommand:
        self.t += 1
        n = machine_action.shape[0]
        torque = -2.0 * torch.sign(td["observation"][:, 2:3])
        return OperatorCommand(torque, torch.full((n,), self.t % 2 == 0),
                               torch.full((n,), -1))


def test_fusion_on_a_gymnasium_pendulum_with_custom_keys():
    weight = MachineWeight("constant", 0.25)
    env = TransformedEnv(SerialEnv(2, lambda: GymEnv("Pendulum-v1")), Compose(
        HMCDMFusion(weight, record_key="fusion", human_action_key=("person", "torque"),
                    human_active_key=("person", "on")),
        HumanInput(SteadyHand(), weight, to_actor=lambda a: a,
                   human_action_key=("person", "torque"), human_active_key=("person", "on"))))
    env.set_seed(0)
    collector = Collector(env, None, frames_per_batch=12, total_frames=12,
                          postproc=executed_action_postproc(
                              record_key="fusion", human_action_key=("person", "torque"),
                              human_active_key=("person", "on")))
    data = next(iter(collector))
    collector.shutdown()
    machine, human = data["machine", "action"], data["person", "torque"]
    on = data["person", "on"]
    assert on.any() and (~on).any()
    assert set(human[on[..., 0]].abs().flatten().tolist()) == {2.0}
    # the stored action is the fusion at w_m = 0.25 where the operator was on, a_m elsewhere
    torch.testing.assert_close(data["action"],
                               torch.where(on, 0.25 * machine + 0.75 * human, machine))
    assert (data["w_m"] == 0.25).all()
