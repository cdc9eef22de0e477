#include <catch2/catch.hpp>

#include "core/ops.h"
#include "core/random.h"

using namespace rag6d;

TEST_CASE("views share storage and contiguous() copies only when needed") {
  Tensor a = arange(24).reshape({2, 3, 4});
  CHECK(a.is_contiguous());
  CHECK(a.contiguous().storage() == a.storage());

  Tensor p = a.permute({2, 0, 1});
  CHECK(p.shape() == Shape{4, 2, 3});
  CHECK(p.storage() == a.storage());
  CHECK_FALSE(p.is_contiguous());
  CHECK(p.at({3, 1, 2}) == a.at({1, 2, 3}));
  Tensor pc = p.contiguous();
  CHECK(pc.storage() != a.storage());
  CHECK(pc.at({3, 1, 2}) == 23);

  Tensor s = a.slice(2, 1, 4, 2);  // columns 1 and 3
  CHECK(s.shape() == Shape{2, 3, 2});
  CHECK(s.at({1, 2, 1}) == 23);
  CHECK(a.select(1, 2).at({1, 3}) == 23);
  CHECK(a.narrow(0, 1, 1).shape() == Shape{1, 3, 4});

  Tensor e = arange(3).reshape({3, 1}).expand({2, 3, 4});
  CHECK(e.strides() == Shape{0, 1, 0});
  CHECK(e.at({1, 2, 3}) == 2);
  CHECK(a.unsqueeze(1).shape() == Shape{2, 1, 3, 4});
  CHECK(a.unsqueeze(-1).shape() == Shape{2, 3, 4, 1});
  CHECK(a.unsqueeze(1).squeeze(1).shape() == a.shape());
  CHECK(a.flatten(1).shape() == Shape{2, 12});
  CHECK(a.reshape({-1, 6}).shape() == Shape{4, 6});
}

TEST_CASE("writing through a view changes the base tensor and bumps the version") {
  Tensor a = zeros({3, 3});
  const uint64_t v0 = a.storage()->version;
  a.slice(1, 1, 2).fill_(5);
  CHECK(a.at({2, 1}) == 5);
  CHECK(a.at({2, 2}) == 0);
  CHECK(a.storage()->version > v0);
  a.transpose(0, 1).copy_(arange(3).reshape({1, 3}).expand({3, 3}));
  CHECK(a.at({2, 0}) == 2);  // a^T rows are 0 1 2, so a's row i is all i
}

TEST_CASE("float64 tensors and conversions") {
  Tensor d = from_vector({1.5, -2.25}, {2}, DType::F64);
  CHECK(d.dtype() == DType::F64);
  Tensor f = d.to(DType::F32);
  CHECK(f.dtype() == DType::F32);
  CHECK(f.at({1}) == -2.25);
  CHECK_THROWS_WITH(f.data<double>(), Catch::Contains("float32"));
}

TEST_CASE("seeded random initialisation is reproducible") {
  Generator g1(42), g2(42);
  CHECK(randn({5}, g1).to_floats() == randn({5}, g2).to_floats());
  Tensor u = rand({1000}, g1);
  const auto v = u.to_doubles();
  CHECK(*std::min_element(v.begin(), v.end()) >= 0);
  CHECK(*std::max_element(v.begin(), v.end()) < 1);
}

TEST_CASE("printing elides long dimensions") {
  const std::string s = arange(20).str(3);
  CHECK(s.find("shape=[20]") != std::string::npos);
  CHECK(s.find("...") != std::string::npos);
  CHECK(s.find("19") != std::string::npos);
}

TEST_CASE("bad shapes and dimensions name the op and the shapes") {
  Tensor a = zeros({2, 3});
  CHECK_THROWS_WITH(a.reshape({4, 2}), Catch::Contains("reshape [2, 3]"));
  CHECK_THROWS_WITH(a.permute({0, 0}), Catch::Contains("permute"));
  CHECK_THROWS_WITH(a.expand({4, 3, 2}), Catch::Contains("expand: cannot expand [2, 3] to [4, 3, 2]"));
  CHECK_THROWS_WITH(a.squeeze(0), Catch::Contains("squeeze"));
  CHECK_THROWS_WITH(a.transpose(0, 5), Catch::Contains("out of range"));
  CHECK_THROWS_WITH(add(a, zeros({3, 2})), Catch::Contains("add: shapes [2, 3] and [3, 2] do not broadcast"));
  CHECK_THROWS_WITH(matmul(a, zeros({2, 3})), Catch::Contains("matmul: inner sizes differ in [2, 3] x [2, 3]"));
  CHECK_THROWS_WITH(add(a, zeros({2, 3}, DType::F64)), Catch::Contains("dtypes differ"));
  CHECK_THROWS_WITH(a.permute({1, 0}).view({6}), Catch::Contains("not contiguous"));
  CHECK_THROWS_WITH(cat({a, zeros({3, 3})}, 1), Catch::Contains("cat"));
}

TEST_CASE("a tensor over memory owned elsewhere reads it in place and keeps its owner alive") {
  auto owner = std::make_shared<std::vector<float>>(std::vector<float>{1, 2, 3, 4, 5, 6});
  std::weak_ptr<std::vector<float>> watch = owner;
  Tensor t;
  {
    auto storage = std::make_shared<Storage>(owner->data(), owner->size() * sizeof(float), owner);
    t = Tensor::from_storage(storage, {2, 3}, {3, 1}, 0, DType::F32);
    owner.reset();
  }
  CHECK_FALSE(watch.expired());
  CHECK(t.transpose(0, 1).contiguous().to_floats() == std::vector<float>{1, 4, 2, 5, 3, 6});
  t.fill_(7);
  CHECK(watch.lock()->at(5) == 7);
  t = Tensor();
  CHECK(watch.expired());
}
