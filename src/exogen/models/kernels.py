"""The paper's composite kernel ``1^2 + Matern(l=2, nu=1.5) + White(noise_level=1)``.

Built from ``sklearn.gaussian_process.kernels`` so that GPR can optimise its
hyperparameters by marginal likelihood and SVR can use it as a fixed kernel.

Beware of ``WhiteKernel``: scikit-learn adds its noise only when the kernel is called as
``k(X)`` (``Y=None``); ``k(X, X)`` and every cross-kernel ``k(X, Y)`` get zero from it. GPR
calls ``k(X)`` on its training data, so there the White term is the observation noise.
SVR with a kernel callable calls ``k(X, X)``, so there the White term contributes nothing;
see ``exogen.models.svr`` for the convention our SVR follows.
"""

from __future__ import annotations

from sklearn.gaussian_process.kernels import ConstantKernel, Kernel, Matern, WhiteKernel

PAPER_CONSTANT = 1.0
PAPER_LENGTH_SCALE = 2.0
PAPER_NU = 1.5
PAPER_NOISE_LEVEL = 1.0


def paper_kernel(
    constant_value: float = PAPER_CONSTANT,
    length_scale: float = PAPER_LENGTH_SCALE,
    nu: float = PAPER_NU,
    noise_level: float = PAPER_NOISE_LEVEL,
) -> Kernel:
    """``ConstantKernel(c) + Matern(length_scale, nu) + WhiteKernel(noise_level)``; the
    defaults are the paper's values. The hyperparameter bounds are scikit-learn's defaults,
    which is what GPR's marginal-likelihood optimisation searches within."""
    return (
        ConstantKernel(constant_value=constant_value)
        + Matern(length_scale=length_scale, nu=nu)
        + WhiteKernel(noise_level=noise_level)
    )
