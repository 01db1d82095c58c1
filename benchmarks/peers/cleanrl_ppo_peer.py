"""PPO for continuous actions in one file, CleanRL-style, on quad2d/Hover-v0 through ``gymnasium.make_vec``.

A short, faithful rendering of CleanRL's ``ppo_continuous_action.py`` (torch):
hyperparameters in one dataclass at the top, then the rollout, the advantage
(GAE) and the update phases as visible blocks.  It differs from CleanRL's file
in two places only, both because quad2d gives a native vector env:

* the envs come from ``gymnasium.make_vec(..., vectorization_mode=
  "vector_entry_point")`` (quad2d's batched physics) instead of a
  ``SyncVectorEnv`` of wrapped single envs (no observation or reward
  normalisation wrappers);
* quad2d's vector env autoresets in ``SAME_STEP`` mode, so the observation
  after a step is already the next episode's where one ended; an episode cut
  by the time limit gets ``gamma * V(final_obs)`` added to its last reward
  (``infos["final_obs"]``), where CleanRL drops that bootstrap.

Run in the peers environment (torch is not in the book's)::

    .venv-peers/bin/python benchmarks/peers/cleanrl_ppo_peer.py --total-timesteps 65536

It prints one line per iteration (env steps, mean return of the episodes that
ended, approx_kl, clipfrac, explained variance) and, at the end, the success
rate of the deterministic policy by ``quad2d.learn.evaluate`` on 1000 held-out
starts.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import torch
import torch.nn as nn
from torch.distributions.normal import Normal

import quad2d.envs  # noqa: F401  (registers quad2d/Hover-v0)


@dataclass
class Args:
    """Hyperparameters (CleanRL's ``ppo_continuous_action.py`` defaults, except ``num_envs``)."""

    env_id: str = "quad2d/Hover-v0"
    seed: int = 1_000_000  # training starts at or above quad2d.learn.evaluate.TRAIN_SEED_BASE
    total_timesteps: int = 1_000_000
    learning_rate: float = 3e-4
    num_envs: int = 8
    num_steps: int = 2048
    anneal_lr: bool = True
    gamma: float = 0.99
    gae_lambda: float = 0.95
    num_minibatches: int = 32
    update_epochs: int = 10
    norm_adv: bool = True
    clip_coef: float = 0.2
    clip_vloss: bool = True
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5


def layer_init(layer, std=np.sqrt(2), bias_const=0.0):
    """Orthogonal weights of gain ``std``, constant bias (CleanRL's initialisation)."""
    torch.nn.init.orthogonal_(layer.weight, std)
    torch.nn.init.constant_(layer.bias, bias_const)
    return layer


class Agent(nn.Module):
    """Critic and Gaussian actor, two 64-64 tanh networks, state-independent log std."""

    def __init__(self, n_obs: int, n_act: int):
        super().__init__()
        self.critic = nn.Sequential(layer_init(nn.Linear(n_obs, 64)), nn.Tanh(), layer_init(nn.Linear(64, 64)),
                                    nn.Tanh(), layer_init(nn.Linear(64, 1), std=1.0))
        self.actor_mean = nn.Sequential(layer_init(nn.Linear(n_obs, 64)), nn.Tanh(), layer_init(nn.Linear(64, 64)),
                                        nn.Tanh(), layer_init(nn.Linear(64, n_act), std=0.01))
        self.actor_logstd = nn.Parameter(torch.zeros(1, n_act))

    def get_value(self, x):
        """V(x), shape (B, 1)."""
        return self.critic(x)

    def get_action_and_value(self, x, action=None):
        """A sampled (or the given) action, its log-probability, the entropy and V(x)."""
        action_mean = self.actor_mean(x)
        probs = Normal(action_mean, torch.exp(self.actor_logstd.expand_as(action_mean)))
        if action is None:
            action = probs.sample()
        return action, probs.log_prob(action).sum(1), probs.entropy().sum(1), self.critic(x)


class TorchPolicy:
    """The agent's mean action, clipped to [-1, 1], as a quad2d policy (``act(obs)``)."""

    def __init__(self, agent: Agent):
        self.agent = agent

    def act(self, obs) -> np.ndarray:
        """Actions (N, 2) for observations (N, obs_dim)."""
        with torch.no_grad():
            return np.clip(self.agent.actor_mean(torch.as_tensor(obs, dtype=torch.float32)).numpy(), -1.0, 1.0)


def train(args: Args, log=print) -> tuple:
    """Train; return the agent and one record per iteration."""
    batch_size = args.num_envs * args.num_steps
    minibatch_size = batch_size // args.num_minibatches
    num_iterations = max(1, args.total_timesteps // batch_size)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)

    envs = gym.make_vec(args.env_id, num_envs=args.num_envs, vectorization_mode="vector_entry_point")
    n_obs, n_act = envs.single_observation_space.shape[0], envs.single_action_space.shape[0]
    agent = Agent(n_obs, n_act)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.learning_rate, eps=1e-5)

    obs = torch.zeros((args.num_steps, args.num_envs, n_obs))
    actions = torch.zeros((args.num_steps, args.num_envs, n_act))
    logprobs = torch.zeros((args.num_steps, args.num_envs))
    rewards = torch.zeros((args.num_steps, args.num_envs))
    dones = torch.zeros((args.num_steps, args.num_envs))
    values = torch.zeros((args.num_steps, args.num_envs))

    global_step, start_time, records = 0, time.perf_counter(), []
    next_obs, _ = envs.reset(seed=args.seed)
    next_obs, next_done = torch.Tensor(next_obs), torch.zeros(args.num_envs)
    ep_return, finished = np.zeros(args.num_envs), []
    for iteration in range(1, num_iterations + 1):
        if args.anneal_lr:
            optimizer.param_groups[0]["lr"] = (1.0 - (iteration - 1.0) / num_iterations) * args.learning_rate

        # 1. rollout
        for step in range(args.num_steps):
            global_step += args.num_envs
            obs[step], dones[step] = next_obs, next_done
            with torch.no_grad():
                action, logprob, _, value = agent.get_action_and_value(next_obs)
                values[step] = value.flatten()
            actions[step], logprobs[step] = action, logprob
            next_obs_np, reward, terminations, truncations, infos = envs.step(np.clip(action.numpy(), -1.0, 1.0))
            ep_return += reward
            done = np.logical_or(terminations, truncations)
            if truncations.any():  # SAME_STEP autoreset: bootstrap a time-limit cut from its final observation
                with torch.no_grad():
                    v_final = agent.get_value(torch.Tensor(infos["final_obs"])).flatten().numpy()
                reward = reward + args.gamma * np.where(truncations, v_final, 0.0)
            finished.extend(ep_return[done].tolist())
            ep_return[done] = 0.0
            rewards[step] = torch.tensor(reward, dtype=torch.float32)
            next_obs, next_done = torch.Tensor(next_obs_np), torch.Tensor(done.astype(np.float32))

        # 2. advantages (GAE)
        with torch.no_grad():
            next_value = agent.get_value(next_obs).reshape(1, -1)
            advantages = torch.zeros_like(rewards)
            lastgaelam = 0
            for t in reversed(range(args.num_steps)):
                if t == args.num_steps - 1:
                    nextnonterminal, nextvalues = 1.0 - next_done, next_value
                else:
                    nextnonterminal, nextvalues = 1.0 - dones[t + 1], values[t + 1]
                delta = rewards[t] + args.gamma * nextvalues * nextnonterminal - values[t]
                advantages[t] = lastgaelam = delta + args.gamma * args.gae_lambda * nextnonterminal * lastgaelam
            returns = advantages + values

        # 3. update
        b_obs, b_logprobs = obs.reshape((-1, n_obs)), logprobs.reshape(-1)
        b_actions, b_advantages = actions.reshape((-1, n_act)), advantages.reshape(-1)
        b_returns, b_values = returns.reshape(-1), values.reshape(-1)
        b_inds, clipfracs = np.arange(batch_size), []
        for epoch in range(args.update_epochs):
            np.random.shuffle(b_inds)
            for start in range(0, batch_size, minibatch_size):
                mb_inds = b_inds[start:start + minibatch_size]
                _, newlogprob, entropy, newvalue = agent.get_action_and_value(b_obs[mb_inds], b_actions[mb_inds])
                logratio = newlogprob - b_logprobs[mb_inds]
                ratio = logratio.exp()
                with torch.no_grad():
                    approx_kl = ((ratio - 1) - logratio).mean()
                    clipfracs += [((ratio - 1.0).abs() > args.clip_coef).float().mean().item()]
                mb_advantages = b_advantages[mb_inds]
                if args.norm_adv:
                    mb_advantages = (mb_advantages - mb_advantages.mean()) / (mb_advantages.std() + 1e-8)
                pg_loss1 = -mb_advantages * ratio
                pg_loss2 = -mb_advantages * torch.clamp(ratio, 1 - args.clip_coef, 1 + args.clip_coef)
                pg_loss = torch.max(pg_loss1, pg_loss2).mean()
                newvalue = newvalue.view(-1)
                if args.clip_vloss:
                    v_loss_unclipped = (newvalue - b_returns[mb_inds]) ** 2
                    v_clipped = b_values[mb_inds] + torch.clamp(newvalue - b_values[mb_inds], -args.clip_coef,
                                                                args.clip_coef)
                    v_loss_clipped = (v_clipped - b_returns[mb_inds]) ** 2
                    v_loss = 0.5 * torch.max(v_loss_unclipped, v_loss_clipped).mean()
                else:
                    v_loss = 0.5 * ((newvalue - b_returns[mb_inds]) ** 2).mean()
                loss = pg_loss - args.ent_coef * entropy.mean() + v_loss * args.vf_coef
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
                optimizer.step()

        y_pred, y_true = b_values.numpy(), b_returns.numpy()
        var_y = np.var(y_true)
        explained_var = np.nan if var_y == 0 else 1 - np.var(y_true - y_pred) / var_y
        record = {"iteration": iteration, "env_steps": global_step, "seconds": time.perf_counter() - start_time,
                  "mean_return": float(np.mean(finished)) if finished else float("nan"),
                  "approx_kl": float(approx_kl), "clipfrac": float(np.mean(clipfracs)),
                  "explained_variance": float(explained_var)}
        finished = []
        records.append(record)
        log(f"iteration {iteration}: {global_step} steps, return {record['mean_return']:.1f}, "
            f"approx_kl {record['approx_kl']:.4f}, clipfrac {record['clipfrac']:.3f}, "
            f"explained variance {record['explained_variance']:.3f}")
    envs.close()
    return agent, records


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--total-timesteps", type=int, default=Args.total_timesteps)
    parser.add_argument("--num-envs", type=int, default=Args.num_envs)
    a = parser.parse_args(argv)
    if a.total_timesteps < 1 or a.num_envs < 1:
        parser.error("--total-timesteps and --num-envs must be whole numbers >= 1")
    agent, _ = train(Args(total_timesteps=a.total_timesteps, num_envs=a.num_envs))
    from quad2d.learn import evaluate

    report = evaluate(TorchPolicy(agent), "quad2d/Hover-v0", episodes=1000, seed=0)
    print(f"success on 1000 held-out starts: {report['success_rate']:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
