"""rag6d.models: the encoders from their blocks, forward on numpy batches, features as arrays over the tensors."""
import unittest

import numpy as np

import rag6d

TINY_VIT = {"arch": "dinov2", "embed_dim": 32, "depth": 1, "heads": 2, "patch": 14}


class Encoders(unittest.TestCase):
    def test_vit_features_have_dinov2_names_and_shapes_for_any_input_layout(self):
        vit = rag6d.models.Encoder(TINY_VIT)
        x = np.random.default_rng(1).standard_normal((2, 3, 28, 42)).astype(np.float32)
        features = vit.forward(x)
        self.assertEqual(sorted(features), ["x_norm_clstoken", "x_norm_patchtokens"])
        self.assertEqual(features["x_norm_clstoken"].shape, (2, 32))
        self.assertEqual(features["x_norm_patchtokens"].shape, (2, 6, 32))
        self.assertEqual(features["x_norm_patchtokens"].dtype, np.float32)
        self.assertFalse(features["x_norm_patchtokens"].flags.owndata)  # over the tensor's memory, not a copy
        # A strided view, float64 and a Fortran-ordered copy give the same numbers.
        wide = np.zeros((2, 3, 28, 84), dtype=np.float32)
        wide[..., ::2] = x
        for same in (wide[..., ::2], x.astype(np.float64), np.asfortranarray(x)):
            np.testing.assert_array_equal(vit.forward(same)["x_norm_patchtokens"], features["x_norm_patchtokens"])

    def test_resnet_features(self):
        resnet = rag6d.models.Encoder({"arch": "resnet", "depth": 18})
        features = resnet.forward(np.zeros((1, 3, 64, 64), dtype=np.float32))
        self.assertEqual(features["layer4"].shape, (1, 512, 2, 2))
        self.assertEqual(features["pool"].shape, (1, 512))

    def test_errors_keep_their_messages(self):
        with self.assertRaisesRegex(RuntimeError, "encoder block.*emb_dim"):
            rag6d.models.Encoder({"arch": "dinov2", "emb_dim": 32})
        with self.assertRaisesRegex(RuntimeError, "no_such.safetensors"):
            rag6d.models.Encoder(dict(TINY_VIT, weights="no_such.safetensors"))
        with self.assertRaisesRegex(ValueError, r"VisionTransformer: expected \(N, 3, H, W\)"):
            rag6d.models.Encoder(TINY_VIT).forward(np.zeros((1, 3, 20, 28), dtype=np.float32))


if __name__ == "__main__":
    unittest.main()
