"""The generator's autoencoder (docs/method.md, Generator) in plain numpy (Debian has no trainer that mixes activations per
layer in one MLP): encoder 25 -> 20 (ReLU) -> 15 (linear) -> 10 (ReLU) -> 5 (linear), decoder
5 -> 10 (ReLU) -> 15 (linear) -> 20 (ReLU) -> 25 (linear); Adam, mean squared error, mini-batches."""
import numpy as np

ENCODER = [(25, 20, "relu"), (20, 15, "linear"), (15, 10, "relu"), (10, 5, "linear")]
DECODER = [(5, 10, "relu"), (10, 15, "linear"), (15, 20, "relu"), (20, 25, "linear")]


class Autoencoder:
    def __init__(self, seed=0, lr=1e-3):
        self.rng = np.random.default_rng(seed)
        self.lr = lr
        self.layers = []  # [W (out, in), b (out,), activation]
        for n_in, n_out, act in ENCODER + DECODER:
            scale = np.sqrt(2.0 / n_in) if act == "relu" else np.sqrt(1.0 / n_in)
            self.layers.append([self.rng.normal(0.0, scale, (n_out, n_in)), np.zeros(n_out), act])
        self.n_encoder = len(ENCODER)

    def _forward(self, x, layers):
        acts = [x]
        for W, b, act in layers:
            x = x @ W.T + b
            if act == "relu":
                x = np.maximum(x, 0.0)
            acts.append(x)
        return acts

    def fit(self, X, epochs=512, batch=32, beta1=0.9, beta2=0.999, eps=1e-8):
        X = np.asarray(X, dtype=np.float64)
        m = [[np.zeros_like(W), np.zeros_like(b)] for W, b, _ in self.layers]
        v = [[np.zeros_like(W), np.zeros_like(b)] for W, b, _ in self.layers]
        step = 0
        for _ in range(epochs):
            order = self.rng.permutation(len(X))
            for start in range(0, len(X), batch):
                xb = X[order[start:start + batch]]
                acts = self._forward(xb, self.layers)
                grad = 2.0 * (acts[-1] - xb) / xb.size  # d(mean squared error)/d(output)
                step += 1
                c1, c2 = 1.0 - beta1 ** step, 1.0 - beta2 ** step
                for i in range(len(self.layers) - 1, -1, -1):
                    W, b, act = self.layers[i]
                    if act == "relu":
                        grad = grad * (acts[i + 1] > 0.0)
                    gW, gb = grad.T @ acts[i], grad.sum(axis=0)
                    grad = grad @ W
                    for k, g in ((0, gW), (1, gb)):
                        m[i][k] = beta1 * m[i][k] + (1.0 - beta1) * g
                        v[i][k] = beta2 * v[i][k] + (1.0 - beta2) * g * g
                        self.layers[i][k] = self.layers[i][k] - self.lr * (m[i][k] / c1) / (np.sqrt(v[i][k] / c2) + eps)
        return self

    def encode(self, X):
        return self._forward(np.asarray(X, dtype=np.float64), self.layers[:self.n_encoder])[-1]

    def decode(self, Zl):
        return self._forward(np.asarray(Zl, dtype=np.float64), self.layers[self.n_encoder:])[-1]

    def reconstruct(self, X):
        return self.decode(self.encode(X))

    def decoder_layers(self):
        """(weights [out][in], bias, activation) for eemc_export.export_mlp_layers."""
        return [(W, b, act) for W, b, act in self.layers[self.n_encoder:]]
