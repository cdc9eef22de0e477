#pragma once
// What the pose module (pose/estimate_pose.h) takes from the trained network: the keys of an
// object at area-uniform surface samples, and the query image of one crop's forward pass.
#include "models/rag6d_model.h"
#include "pose/pose_inputs.h"
#include "train/object_models.h"

namespace rag6d {

// `count` surface samples of the object (seeded by its id), their keys, and its diameter (mm).
ObjectKeys object_keys(Rag6dModel& model, int obj_id, const ObjectModel& object, double diameter, int count);

// The query embeddings and mask logits of a forward pass on one crop.
QueryImage query_image(const NetworkOutput& out);

}  // namespace rag6d
