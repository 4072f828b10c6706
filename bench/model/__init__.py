"""The paper's machine model: nonlinear equations of motion, linear response, steady state, absorber.

Modules: :mod:`~bench.model.kinematics` (frames, point kinematics), :mod:`~bench.model.eom`
(``B(q) q'' = p``, Eqs. 14/24), :mod:`~bench.model.linear` (M, C, G, K, unbalance response),
:mod:`~bench.model.response` (landmarks, Campbell data), :mod:`~bench.model.steady` (periodic steady
state) and :mod:`~bench.model.absorber` (Eqs. 25-26, rod stress).
"""
