// rag6d.models: the image encoders, built from an encoder block as `rag6d forward` takes it (a dict
// such as {"arch": "dinov2", "embed_dim": 384, "depth": 12, "heads": 6, "weights": "vits14.safetensors"}),
// run in eval mode on numpy batches (N, 3, H, W).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "core/autograd.h"
#include "models/encoders.h"
#include "python/bindings.h"
#include "python/numpy_tensor.h"

namespace py = pybind11;

namespace rag6d::python {

void bind_models(py::module_& m) {
  py::class_<nn::FeatureExtractor, std::shared_ptr<nn::FeatureExtractor>>(m, "Encoder")
      .def(py::init([](const py::dict& block, const std::string& base_dir) {
             const EncoderBlock b = parse_encoder_block(nlohmann::json::parse(to_json_text(block)), "encoder block");
             auto encoder = make_encoder(b, base_dir);
             encoder->eval();
             return encoder;
           }),
           py::arg("block"), py::arg("base_dir") = ".",
           "An encoder from its block (SPEC §3); a relative \"weights\" path resolves against base_dir.")
      .def(
          "forward",
          [](nn::FeatureExtractor& encoder, const py::array& images) {
            const Tensor x = tensor_from_numpy(images);
            std::map<std::string, Tensor> features;
            {
              py::gil_scoped_release released;
              NoGradGuard no_grad;
              features = encoder.named_features(x);
            }
            py::dict out;
            for (const auto& [name, t] : features) out[name.c_str()] = numpy_from_tensor(t);
            return out;
          },
          py::arg("images"),
          "Named features of a float32 batch (N, 3, H, W) (ImageNet-normalised): x_norm_clstoken and\n"
          "x_norm_patchtokens (dinov2), or conv1, layer1..layer4 and pool (resnet). Arrays share the tensors' memory.")
      .def("num_parameters", &nn::FeatureExtractor::num_parameters);
}

}  // namespace rag6d::python
