// One JSON form of a Gaussian emission, shared by the HMM and the dual model files: the round
// trip is exact, both files embed the same object, and a covariance that is not positive definite
// is a ParseError naming the file and the key in both (not a numerical failure of the load).
#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <string>

#include "duet/io/error.hpp"
#include "duet/model/dual_hmm.hpp"
#include "duet/model/emission.hpp"
#include "duet/model/gaussian_hmm.hpp"
#include "duet/model/model_file.hpp"
#include "test_support.hpp"

namespace duet {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

GaussianEmission two_states(CovarianceType type) {
  VectorXd mu0(2), mu1(2);
  mu0 << 1.0, -2.0;
  mu1 << 0.25, 3.0;
  MatrixXd s0(2, 2);
  s0 << 2.0, 0.6, 0.6, 1.0;
  if (type == CovarianceType::Diagonal) s0(0, 1) = s0(1, 0) = 0.0;
  return GaussianEmission({Gaussian(mu0, s0), Gaussian(mu1, 0.5 * MatrixXd::Identity(2, 2))}, type);
}

// Symmetric with eigenvalues 3 and −1 (eigenvectors (1, 1) and (1, −1)): not positive definite.
nlohmann::json indefinite_2x2() {
  MatrixXd m(2, 2);
  m << 1.0, 2.0, 2.0, 1.0;
  return matrix_to_json(m);
}

// The message of the ParseError `load` throws; a failure (and "") when it throws none.
std::string parse_error_of(const std::function<void()>& load) {
  try {
    load();
  } catch (const ParseError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ParseError";
  return "";
}

void expect_parse_error_naming(const std::function<void()>& load, const std::string& file,
                               const std::string& key) {
  const std::string what = parse_error_of(load);
  EXPECT_NE(what.find(file), std::string::npos) << what;
  EXPECT_NE(what.find(key), std::string::npos) << what;
  EXPECT_NE(what.find("positive definite"), std::string::npos) << what;
}

void expect_parse_error_naming_key(const nlohmann::json& j, const std::string& key) {
  const std::string what =
      parse_error_of([&] { GaussianEmission::from_json(j, "dual.emission_b", "m.duet"); });
  EXPECT_NE(what.find("m.duet"), std::string::npos) << what;
  EXPECT_NE(what.find(key), std::string::npos) << what;
}

TEST(GaussianEmissionJson, RoundTripIsExactForBothCovarianceTypes) {
  for (const CovarianceType type : {CovarianceType::Full, CovarianceType::Diagonal}) {
    const GaussianEmission e = two_states(type);
    const nlohmann::json j = e.to_json();
    EXPECT_EQ(j.at("covariance"), type == CovarianceType::Full ? "full" : "diagonal");
    const GaussianEmission back = GaussianEmission::from_json(j, "e", "e.json");
    EXPECT_EQ(back.covariance_type(), type);
    ASSERT_EQ(back.states(), 2);
    for (Eigen::Index s = 0; s < 2; ++s) {
      EXPECT_EQ(back.state(s).mean(), e.state(s).mean());
      EXPECT_EQ(back.state(s).covariance(), e.state(s).covariance());
    }
    EXPECT_EQ(back.to_json().dump(), j.dump());
  }
}

TEST(GaussianEmissionJson, BadObjectsAreParseErrorsNamingTheKey) {
  const nlohmann::json good = two_states(CovarianceType::Full).to_json();
  for (const char* key : {"covariance", "means", "covariances"}) {
    nlohmann::json j = good;
    j.erase(key);
    expect_parse_error_naming_key(j, std::string("dual.emission_b.") + key);
  }
  nlohmann::json unknown_type = good;
  unknown_type["covariance"] = "spherical";
  expect_parse_error_naming_key(unknown_type, "dual.emission_b.covariance");
  nlohmann::json one_covariance = good;
  one_covariance["covariances"].erase(1);
  expect_parse_error_naming_key(one_covariance, "dual.emission_b.covariances");
  nlohmann::json wrong_size = good;
  wrong_size["covariances"][1] = matrix_to_json(MatrixXd::Identity(3, 3));
  expect_parse_error_naming_key(wrong_size, "dual.emission_b.covariances[1]");
  EXPECT_THROW(GaussianEmission::from_json(nlohmann::json::array(), "e", "e.json"), ParseError);
}

TEST(GaussianEmissionJson, HmmAndDualFilesEmbedTheSameObject) {
  const GaussianEmission e = two_states(CovarianceType::Full);
  const GaussianHmm hmm(VectorXd::Constant(2, 0.5), MatrixXd::Constant(2, 2, 0.5), e);
  const nlohmann::json hj = hmm.to_json();
  const nlohmann::json ej = e.to_json();
  ASSERT_EQ(ej.size(), 3u);
  for (const auto& [key, value] : ej.items()) EXPECT_EQ(hj.at(key), value) << key;
}

TEST(GaussianEmissionJson, IndefiniteCovarianceInAnHmmIsAParseError) {
  const GaussianHmm hmm(VectorXd::Constant(2, 0.5), MatrixXd::Constant(2, 2, 0.5),
                        two_states(CovarianceType::Full));
  nlohmann::json j = hmm.to_json();
  j["covariances"][1] = indefinite_2x2();
  expect_parse_error_naming([&] { GaussianHmm::from_json(j, "bad-hmm.duet"); }, "bad-hmm.duet",
                            "hmm.covariances[1]");
}

// A dual model trained on two one-point people (2 states, 3 dimensions kept), saved, and its
// B emission's first covariance replaced by an indefinite 3 × 3 matrix before loading the file.
TEST(GaussianEmissionJson, IndefiniteCovarianceInADualModelFileIsAParseError) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 10.0);
  TrainingPair pair;
  pair.a.point_names = pair.b.point_names = {"p"};
  pair.a.positions_mm.resize(200, 3);
  pair.b.positions_mm.resize(200, 3);
  for (int t = 0; t < 200; ++t) {
    const int s = (t / 50) % 2;
    pair.a.positions_mm.row(t) << 500.0 * s + noise(rng), noise(rng), noise(rng);
    pair.b.positions_mm.row(t) << noise(rng), noise(rng), 1000.0 * s + noise(rng);
  }
  DualHmmOptions options;
  options.hmm.states = 2;
  options.eigenspace.dims = 3;
  const DualHmm model = DualHmm::train({pair}, options);
  test::TempDir dir;
  const auto good = dir / "good.duet";
  model.save(good.string());
  EXPECT_EQ(DualHmm::load(good.string()).states(), 2);  // the unbroken file loads

  nlohmann::json body = model.to_json();
  MatrixXd indefinite = MatrixXd::Identity(3, 3);
  indefinite(1, 1) = -1.0;  // eigenvalues 1, −1, 1
  body["emission_b"]["covariances"][0] = matrix_to_json(indefinite);
  const auto bad = dir / "bad.duet";
  write_model_file(bad, "dual", body);
  expect_parse_error_naming([&] { DualHmm::load(bad.string()); }, bad.string(),
                            "dual.emission_b.covariances[0]");
}

}  // namespace
}  // namespace duet
