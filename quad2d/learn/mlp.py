"""A small multilayer perceptron in NumPy, with its backward pass written by hand.

``y = W_L tanh(... tanh(W_1 x + b_1) ...) + b_L``, then ``tanh`` on the output
when ``squash=True`` (actions in [-1, 1]).  All weights live in one flat
vector ``theta`` (what evolution strategies perturb and Adam updates);
:meth:`MLP.unpack` gives views of it, layer by layer.

Shapes: inputs ``x`` of shape (..., n_in), outputs (..., n_out).  A whole
population of parameter vectors (P, n_params) can be evaluated at once on
inputs (P, M, n_in) with :meth:`MLP.forward_population`.
"""

from __future__ import annotations

import numpy as np

from .._checks import check_bool, show, whole_number

__all__ = ["MLP"]


class MLP:
    """A tanh MLP with layer sizes ``sizes = (n_in, h_1, ..., n_out)``.

    Parameters
    ----------
    sizes : sequence of int
        Layer widths, input first, at least two.
    squash : bool
        Whether the output goes through ``tanh`` (into (-1, 1)).

    Examples
    --------
    >>> net = MLP((3, 8, 2))
    >>> theta = net.init(np.random.default_rng(0))
    >>> net.forward(theta, np.zeros((5, 3))).shape
    (5, 2)
    """

    def __init__(self, sizes, squash: bool = True):
        if isinstance(sizes, (str, bytes)) or not hasattr(sizes, "__len__") or len(sizes) < 2:
            raise ValueError(f"sizes must be at least two positive layer widths, got {show(sizes)}")
        self.sizes = tuple(whole_number(s, f"sizes[{k}]", what=" (a layer width)") for k, s in enumerate(sizes))
        self.squash = check_bool(squash, "squash")
        self.shapes = [(a, b) for a, b in zip(sizes[:-1], sizes[1:])]
        self.n_params = sum(a * b + b for a, b in self.shapes)

    def init(self, rng, output_scale: float = 0.1, output=None) -> np.ndarray:
        """Random parameters: Glorot-uniform weights, zero biases, a small last layer.

        Parameters
        ----------
        rng : numpy.random.Generator
        output_scale : float
            Factor on the last layer's weights, so the first outputs are near zero.
        output : array_like, shape (n_out,), optional
            Start the outputs there instead (through the last layer's bias; for
            a squashed network, ``arctanh(output)``): e.g. the hover action.

        Returns
        -------
        ndarray, shape (n_params,)
        """
        theta = np.zeros(self.n_params)
        for k, (W, _) in enumerate(self.unpack(theta)):
            limit = np.sqrt(6.0 / (W.shape[0] + W.shape[1]))
            W[...] = rng.uniform(-limit, limit, W.shape) * (output_scale if k == len(self.shapes) - 1 else 1.0)
        if output is not None:
            out = np.asarray(output, dtype=float)
            self.unpack(theta)[-1][1][...] = np.arctanh(out) if self.squash else out
        return theta

    def unpack(self, theta) -> list:
        """Views ``[(W_1, b_1), ..., (W_L, b_L)]`` into theta (W_k of shape (n_in_k, n_out_k))."""
        out, i = [], 0
        for a, b in self.shapes:
            W = theta[..., i : i + a * b].reshape(theta.shape[:-1] + (a, b))
            i += a * b
            out.append((W, theta[..., i : i + b]))
            i += b
        return out

    def forward(self, theta, x, cache: bool = False):
        """Outputs for inputs x (..., n_in); with ``cache=True`` also what :meth:`backward` needs.

        Parameters
        ----------
        theta : ndarray, shape (n_params,)
        x : ndarray, shape (..., n_in)
        cache : bool

        Returns
        -------
        y : ndarray, shape (..., n_out)
        cache : list, only with ``cache=True``
        """
        h = np.asarray(x, dtype=float)
        acts = [h]
        layers = self.unpack(theta)
        for k, (W, b) in enumerate(layers):
            h = h @ W + b
            if k < len(layers) - 1 or self.squash:
                h = np.tanh(h)
            acts.append(h)
        return (h, acts) if cache else h

    def backward(self, theta, acts, grad_y) -> np.ndarray:
        """Gradient of ``sum(grad_y * y)`` with respect to theta (backpropagation).

        Parameters
        ----------
        theta : ndarray, shape (n_params,)
        acts : list
            The cache of :meth:`forward`.
        grad_y : ndarray, shape (..., n_out)
            Gradient of a scalar with respect to the outputs.

        Returns
        -------
        ndarray, shape (n_params,)
        """
        grad = np.zeros_like(theta)
        layers = self.unpack(theta)
        gl = self.unpack(grad)
        g = np.asarray(grad_y, dtype=float)
        for k in range(len(layers) - 1, -1, -1):
            if k < len(layers) - 1 or self.squash:
                g = g * (1.0 - acts[k + 1] ** 2)  # through tanh
            h = acts[k].reshape(-1, acts[k].shape[-1])
            gf = g.reshape(-1, g.shape[-1])
            gl[k][0][...] = h.T @ gf
            gl[k][1][...] = gf.sum(axis=0)
            g = g @ layers[k][0].T
        return grad

    def input_gradient(self, theta, acts, grad_y) -> np.ndarray:
        """Gradient of ``sum(grad_y * y)`` with respect to the inputs, shape (..., n_in).

        Parameters
        ----------
        theta : ndarray, shape (n_params,)
        acts : list
            The cache of :meth:`forward`.
        grad_y : ndarray, shape (..., n_out)

        Returns
        -------
        ndarray, shape (..., n_in)
        """
        layers = self.unpack(theta)
        g = np.asarray(grad_y, dtype=float)
        for k in range(len(layers) - 1, -1, -1):
            if k < len(layers) - 1 or self.squash:
                g = g * (1.0 - acts[k + 1] ** 2)
            g = g @ layers[k][0].T
        return g

    def forward_population(self, thetas, x) -> np.ndarray:
        """Outputs of P parameter vectors, each on its own M inputs.

        Parameters
        ----------
        thetas : ndarray, shape (P, n_params)
        x : ndarray, shape (P, M, n_in)

        Returns
        -------
        ndarray, shape (P, M, n_out)
        """
        h = np.asarray(x, dtype=float)
        layers = self.unpack(thetas)
        for k, (W, b) in enumerate(layers):
            h = np.matmul(h, W) + b[:, None, :]
            if k < len(layers) - 1 or self.squash:
                h = np.tanh(h)
        return h
