"""Adam (Kingma and Ba 2015): gradient steps scaled by running moment estimates."""

from __future__ import annotations

import numpy as np

from .._checks import check_fraction, positive_number, real_number, whole_number

__all__ = ["Adam"]


class Adam:
    """Adam on a flat parameter vector, for *descent* on a loss.

    ``m = b1 m + (1 - b1) g``, ``v = b2 v + (1 - b2) g^2``, and
    ``theta -= lr m_hat / (sqrt(v_hat) + eps)`` with the bias-corrected
    ``m_hat = m / (1 - b1^t)``, ``v_hat = v / (1 - b2^t)``.

    Parameters
    ----------
    n : int
        Number of parameters.
    lr : float
        Step size.
    b1, b2 : float
        Decay rates of the first and second moment estimates.
    eps : float
        Guards the division.

    Examples
    --------
    >>> opt = Adam(1, lr=0.1)
    >>> theta = np.array([1.0])
    >>> for _ in range(200):
    ...     theta = opt.step(theta, 2 * theta)  # minimise theta^2
    >>> bool(abs(theta[0]) < 0.05)
    True
    """

    def __init__(self, n: int, lr: float = 1e-3, b1: float = 0.9, b2: float = 0.999, eps: float = 1e-8):
        n = whole_number(n, "n", low=0)
        self.lr = real_number(lr, "lr", low=0.0)
        self.b1, self.b2 = check_fraction(b1, "b1"), check_fraction(b2, "b2")
        if self.b1 == 1.0 or self.b2 == 1.0:
            raise ValueError(f"b1 and b2 must be below 1 (the bias correction divides by 1 - b^t), got {b1}, {b2}")
        self.eps = positive_number(eps, "eps", "")
        self.m = np.zeros(n)
        self.v = np.zeros(n)
        self.t = 0

    def step(self, theta: np.ndarray, grad: np.ndarray) -> np.ndarray:
        """Return the parameters after one step along ``-grad``.

        Parameters
        ----------
        theta : ndarray, shape (n,)
        grad : ndarray, shape (n,)
            Gradient of the loss.

        Returns
        -------
        ndarray, shape (n,)
        """
        self.t += 1
        self.m = self.b1 * self.m + (1.0 - self.b1) * grad
        self.v = self.b2 * self.v + (1.0 - self.b2) * grad**2
        m_hat = self.m / (1.0 - self.b1**self.t)
        v_hat = self.v / (1.0 - self.b2**self.t)
        return theta - self.lr * m_hat / (np.sqrt(v_hat) + self.eps)
