"""Command line: train a policy, or evaluate one.

    python -m quad2d.learn train quad2d/Hover-v0 --algo es --seed 0 --out policy.npz
    python -m quad2d.learn evaluate policy.npz --env quad2d/Hover-v0 --episodes 1000 --seed 0
    python -m quad2d.learn train quad2d/Race-v0 --algo ppo --seed 0 --out racer.npz [--track loop] [--laps 1]
        [--gusts | --no-gusts] [--domain-randomisation | --no-domain-randomisation] [--iterations N]
    python -m quad2d.learn evaluate racer.npz --episodes 100 --seed 0 [--perturbation none|mass|gust|both]

``train`` draws a progress bar on stderr, writes the policy (atomically) and
prints one JSON line; the environment options (action mode, track, laps,
domain randomisation, gusts; on top of the tuned training's own for that env and
learner, :func:`quad2d.learn.presets.env_kwargs`) are saved in the policy file.
``evaluate`` prints one JSON object: for a hover policy the success rate,
mean return and final-error percentiles (:func:`~quad2d.learn.evaluate.evaluate`);
for a racer the gate pass, crash and finish rates and the lap-time
distribution of one lap per episode, nominal or perturbed
(:func:`~quad2d.learn.evaluate.evaluate_race`).  Bad input stops with
``error: ...`` on stderr and exit status 2, having written nothing: ``--out``
is checked before training (a file is created and removed beside it), a
training that diverges to non-finite parameters stops with an error and
saves nothing, and a policy file is checked against the limits of
:mod:`quad2d.learn.limits` before its data are loaded.
"""

from __future__ import annotations

import argparse
import json
import sys

from .learners import ALGOS
from .policy import check_output_path, load_policy
from .train import TRAIN_SEED_PURPOSE, train

RACE = "quad2d/Race-v0"


def _parser() -> argparse.ArgumentParser:
    from ..race.tracks import BUILTIN
    from .evaluate import PERTURBATIONS

    parser = argparse.ArgumentParser(prog="python -m quad2d.learn", description="Learn to fly the planar quadcopter.")
    sub = parser.add_subparsers(dest="command", required=True)
    t = sub.add_parser("train", help="train a policy and save it as .npz")
    t.add_argument("env", help="environment id, e.g. quad2d/Hover-v0")
    t.add_argument("--algo", required=True, choices=sorted(ALGOS), help="learning algorithm")
    t.add_argument("--seed", type=int, default=0, help=f"a whole number >= 0 ({TRAIN_SEED_PURPOSE})")
    t.add_argument("--out", required=True, help="where to write the policy (.npz)")
    t.add_argument("--iterations", type=int, default=None,
                   help="training iterations (default: the tuned settings, quad2d.learn.presets)")
    t.add_argument("--action-mode", default=None, choices=["rotors", "rate"], help="default: the env's")
    t.add_argument("--domain-randomisation", action=argparse.BooleanOptionalAction, default=None,
                   help="a new vehicle (m, I, F_max, drag) per episode (default: the tuned settings)")
    t.add_argument("--gusts", action=argparse.BooleanOptionalAction, default=None,
                   help="a gust per episode (default: the tuned settings)")
    t.add_argument("--track", default=None, choices=sorted(BUILTIN), help=f"built-in track ({RACE} only)")
    t.add_argument("--laps", type=int, default=None, help=f"laps per episode ({RACE} only)")
    e = sub.add_parser("evaluate", help="evaluate a saved policy")
    e.add_argument("policy", help="a policy file written by train")
    e.add_argument("--env", default=None, help="environment id (default: the policy's)")
    e.add_argument("--episodes", type=int, default=None, help=f"default: 1000 (hover), 100 ({RACE})")
    e.add_argument("--seed", type=int, default=0,
                   help="first start seed, >= 0, with seed + episodes <= 10**6 (the training starts lie above)")
    e.add_argument("--perturbation", default="none", choices=list(PERTURBATIONS),
                   help=f"mass error or gusts in the laps ({RACE} only)")
    return parser


def _train_env_kwargs(args) -> dict:
    """The environment options of a training run: the tuned ones for the env, then the flags given."""
    from .presets import env_kwargs

    if args.env != RACE and (args.track is not None or args.laps is not None):
        raise ValueError(f"--track and --laps are options of {RACE}, not of {args.env}")
    kw = env_kwargs(args.env, args.algo)
    given = {"action_mode": args.action_mode, "track": args.track, "laps": args.laps,
             "domain_randomisation": args.domain_randomisation, "gusts": args.gusts}
    kw.update({k: v for k, v in given.items() if v is not None})
    return kw


def main(argv=None) -> int:
    """Run the command line; returns the exit status.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default: ``sys.argv[1:]``).
    """
    args = _parser().parse_args(argv)
    try:
        if args.command == "train":
            check_output_path(args.out, "--out")
            summary = train(args.env, args.algo, args.seed, args.out, iterations=args.iterations,
                            env_kwargs=_train_env_kwargs(args), progress=sys.stderr)
            print(json.dumps(summary))
        else:
            from .evaluate import evaluate, evaluate_race

            policy = load_policy(args.policy)
            env_id = args.env or policy.env_id
            if env_id == RACE:
                episodes = 100 if args.episodes is None else args.episodes
                report = evaluate_race(policy, episodes, args.seed, policy.env_kwargs, args.perturbation)
            elif args.perturbation != "none":
                raise ValueError(f"--perturbation is for {RACE}; {env_id} is evaluated as trained")
            else:
                episodes = 1000 if args.episodes is None else args.episodes
                report = evaluate(policy, env_id, episodes, args.seed, policy.env_kwargs)
            print(json.dumps(report))
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
