"""``scheetah analyse``: measurements that explain a training result."""

from __future__ import annotations

import argparse
import json

from scheetah.config import add_config_args, config_from_args


def cmd_analyse_noise(args: argparse.Namespace) -> int:
    from scheetah.analyse.noise import NoiseConfig, measure

    cfg = config_from_args(NoiseConfig, args, run=args.run, checkpoint=args.checkpoint or "")
    result = measure(cfg)
    print(f"noise std: {result['noise_std']}")
    print(f"mean actions:  {result['mean_falls_per_robot_minute']:.3f} falls per robot-minute")
    print(f"noisy actions: {result['noisy_falls_per_robot_minute']:.3f} falls per robot-minute")
    if args.json:
        from scheetah.checks import writable_file

        writable_file(args.json, "--json").write_text(json.dumps(result, indent=2))
    return 0


def add_analyse_parser(sub, parser_class) -> None:
    from scheetah.analyse.noise import NoiseConfig

    analyse = sub.add_parser("analyse", help="measurements that explain a training result")
    asub = analyse.add_subparsers(dest="analysis", required=True, parser_class=parser_class)
    noise = asub.add_parser(
        "noise",
        help="falls per robot-minute of a checkpoint in its training env, mean action against its noise",
        description="The run's training env, every robot at one forward command: falls per robot-minute "
        "with the checkpoint's mean action and, from the same resets, with its exploration noise. A "
        "policy that tracks well when evaluated can still hold its curriculum back by falling under its "
        "own noise (the curriculum scores the noisy training rollouts).",
    )
    noise.add_argument("run", help="a training run directory")
    noise.add_argument("--checkpoint", help="its model_N.pt (default: the newest)")
    add_config_args(noise, NoiseConfig, skip=("run", "checkpoint"))
    noise.add_argument("--json", metavar="FILE", help="also write the numbers as JSON")
    noise.set_defaults(func=cmd_analyse_noise)
