"""Learning to fly from scratch, in NumPy alone: policies, optimisers and four learners.

* :class:`MLP` (:mod:`quad2d.learn.mlp`), :class:`Policy` and :func:`load_policy`
  (``.npz`` files, checked against :mod:`quad2d.learn.limits`), :class:`Adam`;
* the learners, by name in :data:`quad2d.learn.learners.LEARNERS`:
  :func:`train_es`, evolution strategies (policy search);
  :func:`~quad2d.learn.reinforce.train_reinforce`, the likelihood-ratio policy gradient;
  :func:`~quad2d.learn.ppo.train_ppo`, proximal policy optimisation;
  :func:`~quad2d.learn.bptt.train_bptt`, backpropagation through the differentiable simulator;
  :func:`~quad2d.learn.train.train` trains any of them and saves the policy;
* :func:`evaluate`: success rate over many unseen starts; :func:`evaluate_race`:
  gates, crashes and lap times on ``quad2d/Race-v0``, nominal or perturbed;
* :func:`run_seeds` (:mod:`quad2d.learn.experiment`): one learner over many
  seeds at an equal env-step budget, with success curves against exact env
  steps, final tests, and their aggregates over seeds;
* :mod:`quad2d.learn.stats`: the statistics of experiments over seeds (Wilson
  intervals for rates, the IQM, stratified bootstrap confidence intervals,
  learning curves with a band, the probability of improvement).

The learners use the environments of :mod:`quad2d.envs` (which import
gymnasium); ``import quad2d.learn`` itself needs NumPy only.
Command line: ``python -m quad2d.learn train ...`` and ``python -m quad2d.learn evaluate ...``.
"""

from .adam import Adam
from .es import ESConfig, train_es
from .evaluate import ControllerPolicy, evaluate, evaluate_race
from .experiment import Experiment, SeedRun, run_seeds
from .mlp import MLP
from .policy import Policy, load_policy
from .stats import Interval, aggregate_curves, bootstrap_ci, iqm, probability_of_improvement, wilson_interval

__all__ = ["MLP", "Adam", "Policy", "load_policy", "ESConfig", "train_es", "evaluate", "evaluate_race",
           "ControllerPolicy", "Interval", "aggregate_curves", "bootstrap_ci", "iqm", "probability_of_improvement",
           "wilson_interval", "run_seeds", "Experiment", "SeedRun"]
