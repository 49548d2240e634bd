#include "daemon/results/csv_columns.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

TEST(CsvColumns, ReadsTheNamedColumnsInTheOrderAskedAndSkipsACutLastRow) {
  test::ScratchDir dir("hilstation-csv-columns");
  const auto file = dir.write("telemetry.csv", "t_s,a_deg,b_m\n0,1.5,nan\n0.02,-2,inf\n0.04,3");
  const auto columns = read_csv_columns(file, {"b_m", "t_s"});
  ASSERT_EQ(columns.size(), 2u);
  ASSERT_EQ(columns[0].size(), 2u);
  EXPECT_TRUE(std::isnan(columns[0][0]));
  EXPECT_TRUE(std::isinf(columns[0][1]));
  EXPECT_EQ(columns[1], (std::vector<double>{0.0, 0.02}));
}

TEST(CsvColumns, AMissingFileOrColumnIsAnErrorNamingTheFile) {
  test::ScratchDir dir("hilstation-csv-columns");
  EXPECT_THROW((void)read_csv_columns(dir / "none.csv", {"t_s"}), std::runtime_error);
  const auto file = dir.write("telemetry.csv", "t_s,a_deg\n0,1\n");
  try {
    (void)read_csv_columns(file, {"euler_x_deg"});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), file.string() + " has no column euler_x_deg");
  }
}

}  // namespace
}  // namespace hilstation::daemon
