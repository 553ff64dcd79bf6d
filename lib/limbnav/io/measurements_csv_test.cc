#include "limbnav/io/measurements_csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "limbnav/util/error.h"

namespace limbnav {
namespace {

MeasurementRow Row(int frame, const std::string& status) {
  MeasurementRow m;
  m.frame = frame;
  m.status = status;
  m.n_segments = 40 + frame;
  m.n_edge_points = 80;
  m.n_inliers = 77;
  m.n_windows = 9;
  m.n_refined = 70;
  if (status == "ok") {
    m.center_u_px = 512.25 + frame;
    m.center_v_px = 1.0 / 3.0;
    m.radius_px = 88.125;
    m.moon_in_cam_km = Eigen::Vector3d(-1234.5, 0.1 / 7.0, 60000.0 + frame);
    m.cov_km2 << 4.0, 0.5, 0.25, 0.5, 9.0, -1.0, 0.25, -1.0, 900.0;
  }
  m.time_us = 1234.5;
  return m;
}

// The contract text of DESIGN.md "File contracts", expanded.
TEST(MeasurementsCsv, ColumnsAreTheDesignContract) {
  const std::string contract =
      "frame,status,n_segments,n_edge_points,n_inliers,n_windows,n_refined,"
      "center_u_px,center_v_px,radius_px,moon_in_cam_x_km,moon_in_cam_y_km,"
      "moon_in_cam_z_km,cov_xx_km2,cov_xy_km2,cov_xz_km2,cov_yy_km2,"
      "cov_yz_km2,cov_zz_km2,time_us";
  std::string joined;
  for (const std::string& c : MeasurementContractColumns()) {
    joined += (joined.empty() ? "" : ",") + c;
  }
  EXPECT_EQ(joined, contract);
}

TEST(MeasurementsCsv, RoundTripsAndReadsOnlyTheContractAndSigma) {
  const std::vector<MeasurementRow> rows = {
      Row(3, "ok"), Row(4, "no_limb"), Row(7, "ok")};
  // A file with an extra column in the middle and sigma_px_est at the end,
  // as the process stage writes them.
  std::ostringstream text;
  text << "reason_first,";
  for (const std::string& c : MeasurementContractColumns()) text << c << ",";
  text << "sigma_px_est\n";
  for (const MeasurementRow& m : rows) {
    text << "x,";
    for (const std::string& cell : MeasurementContractCells(m)) {
      text << cell << ",";
    }
    text << (m.ok() ? "0.75" : "nan") << "\n";
  }
  const std::vector<MeasurementRow> back =
      ParseMeasurementsCsv(text.str(), "m.csv");
  ASSERT_EQ(back.size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].frame, rows[i].frame);
    EXPECT_EQ(back[i].status, rows[i].status);
    EXPECT_EQ(back[i].n_segments, rows[i].n_segments);
    EXPECT_EQ(back[i].line, static_cast<int>(i) + 2);
    if (rows[i].ok()) {
      EXPECT_EQ(back[i].moon_in_cam_km, rows[i].moon_in_cam_km);
      EXPECT_EQ(back[i].cov_km2, rows[i].cov_km2);
      EXPECT_EQ(back[i].center_v_px, rows[i].center_v_px);
      EXPECT_EQ(back[i].sigma_px_est, 0.75);
    } else {
      EXPECT_TRUE(std::isnan(back[i].moon_in_cam_km.x()));
      EXPECT_TRUE(std::isnan(back[i].sigma_px_est));
    }
  }
}

TEST(MeasurementsCsv, RefusesBadRowsNamingTheLine) {
  auto text_of = [](const std::vector<MeasurementRow>& rows) {
    std::ostringstream t;
    const auto& columns = MeasurementContractColumns();
    for (size_t i = 0; i < columns.size(); ++i) {
      t << (i ? "," : "") << columns[i];
    }
    t << "\n";
    for (const MeasurementRow& m : rows) {
      const auto cells = MeasurementContractCells(m);
      for (size_t i = 0; i < cells.size(); ++i) t << (i ? "," : "") << cells[i];
      t << "\n";
    }
    return t.str();
  };
  auto message = [&](const std::vector<MeasurementRow>& rows) {
    try {
      ParseMeasurementsCsv(text_of(rows), "m.csv");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message({Row(3, "ok"), Row(3, "ok")}).find("m.csv:3"),
            std::string::npos);  // duplicate
  EXPECT_NE(message({Row(5, "ok"), Row(4, "ok")}).find("strictly increasing"),
            std::string::npos);
  MeasurementRow nan_ok = Row(6, "ok");
  nan_ok.cov_km2(1, 1) = NAN;
  EXPECT_NE(message({nan_ok}).find("NaN"), std::string::npos);
  MeasurementRow indefinite = Row(6, "ok");
  indefinite.cov_km2 = -indefinite.cov_km2;
  EXPECT_NE(message({indefinite}).find("positive definite"), std::string::npos);
  EXPECT_EQ(message({Row(1, "no_limb"), Row(2, "ok")}), "accepted");
  EXPECT_THROW(ParseMeasurementsCsv("frame,status\n1,ok\n", "short.csv"),
               Error);
}

}  // namespace
}  // namespace limbnav
