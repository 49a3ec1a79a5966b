// The cloth of pendulum trees: layout, blend, pokes, ids and memory.
#include <gtest/gtest.h>

#include <cmath>

#include "testing.h"

namespace {

TEST(Cloth, DefaultSheetLayout) {
  pendula::World world;
  pdl_ClothDef d;
  pdl_DefaultClothDef(&d);
  pdl_TreeId ids[16];
  const pdl_ClothId cl = pdl_World_AddCloth(world.id(), &d, ids);
  ASSERT_NE(cl, 0u);
  int32_t info[4];
  ASSERT_EQ(pdl_Cloth_GetInfo(cl, info), PDL_OK);
  EXPECT_EQ(info[0], 46);   // (16 - 1) * (2 + 1) + 1 vertex columns
  EXPECT_EQ(info[1], 21);   // 20 rows + the pinned top
  EXPECT_EQ(info[2], 1520); // 16 * 20 verticals + 2 sides * 2 * 15 intervals * 20 rows
  EXPECT_EQ(pdl_World_TreeCount(world.id()), 16);
  const float* v = pdl_Cloth_GetView(cl, 0);
  // A flat 2 x 1.5 m sheet: vertex (r, u) at (-1 + u * 2/45, -r * 1.5/20, 0).
  for (int r = 0; r < 21; ++r)
    for (int u = 0; u < 46; ++u) {
      ASSERT_NEAR(v[3 * (r * 46 + u)], -1.0 + u * 2.0 / 45, 1e-5) << r << "," << u;
      ASSERT_NEAR(v[3 * (r * 46 + u) + 1], -r * 1.5 / 20, 1e-5) << r << "," << u;
    }
  EXPECT_LT(pdl_Cloth_Stretch(cl), 1e-5);
  // A poke wakes only its chain.
  const double push[3] = {0, 0, 0.05};
  ASSERT_EQ(pdl_Tree_Perturb(ids[5], 10, push, 0.0), PDL_OK);
  world.step(1.0 / 60);
  ASSERT_EQ(pdl_Cloth_Update(cl), PDL_OK);
  ASSERT_EQ(pdl_Cloth_GetInfo(cl, info), PDL_OK);
  EXPECT_EQ(info[3], 1);
  EXPECT_GT(v[3 * (11 * 46 + 15) + 2], 0.01f);  // the node below the poke moved out
  EXPECT_EQ(v[3 * (11 * 46 + 30) + 2], 0.f);    // a far chain did not
}

TEST(Cloth, BadDefsIdsAndMemory) {
  const int32_t base = pdl_HeapInUse();
  const pdl_WorldId w = pdl_World_Create(nullptr);
  pdl_ClothDef d;
  pdl_DefaultClothDef(&d);
  d.columns = 1;
  EXPECT_EQ(pdl_World_AddCloth(w, &d, nullptr), 0u);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_COLUMNS);
  pdl_DefaultClothDef(&d);
  d.settling_time[1] = -1;
  EXPECT_EQ(pdl_World_AddCloth(w, &d, nullptr), 0u);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_SETTLING_TIME);
  EXPECT_EQ(pdl_World_TreeCount(w), 0);
  pdl_DefaultClothDef(&d);
  const pdl_ClothId a = pdl_World_AddCloth(w, &d, nullptr), b = pdl_World_AddCloth(w, &d, nullptr);
  ASSERT_NE(a, 0u);
  EXPECT_EQ(pdl_Cloth_Destroy(a), PDL_OK);
  EXPECT_EQ(pdl_Cloth_Destroy(a), PDL_ERR_INVALID_HANDLE);
  EXPECT_EQ(pdl_World_TreeCount(w), 16);
  EXPECT_EQ(pdl_World_Destroy(w), PDL_OK);  // takes cloth b with it
  EXPECT_EQ(pdl_Cloth_Update(b), PDL_ERR_INVALID_HANDLE);
  EXPECT_EQ(pdl_Cloth_GetView(b, 0), nullptr);
  // Slot tables stay; everything else is back.
  const pdl_WorldId w2 = pdl_World_Create(nullptr);
  const int32_t warm = pdl_HeapInUse();
  pdl_World_AddCloth(w2, &d, nullptr);
  pdl_World_Destroy(w2);
  EXPECT_LE(pdl_HeapInUse(), warm);
  EXPECT_GE(pdl_HeapInUse(), base);
}

}  // namespace
