"""Small pure functions of batched state: observations, rewards, terminations, commands.

Every term takes a :class:`~scheetah.mdp.state.State` (tensors over the batch) and returns a tensor
over the batch; weights and parameters live in the task config, never in the function.
"""
