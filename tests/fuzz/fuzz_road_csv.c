/*
 * fuzz_road_csv: the CSV road loader (services/road/road_model.c, through
 * road_model_create_csv_text: what road_model_create does with the file's
 * bytes), then the elevation at a few positions of the road built.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ives_scenario.h"
#include "road_model.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static struct ives_scenario s;
    static int loaded;
    struct ives_err err = {{0}, 0};
    if (!loaded) {
        if (ives_scenario_load(&s, NULL, NULL, 0, &err) < 0)
            return 0;
        loaded = 1;
    }
    struct road_params p = s.road;
    p.profile = ROAD_PROFILE_CSV;
    memcpy(p.csv_path, "fuzz.csv", sizeof "fuzz.csv");
    struct road_model *m = NULL;
    if (road_model_create_csv_text(&m, &p, 20.0, -1.0, 50.0, (const char *)data, size, &err) == 0) {
        double z;
        for (double x = -1.0; x <= 50.0; x += 2.5)
            (void)road_elevation(m, x, &z, &err);
    }
    road_model_free(m);
    return 0;
}
