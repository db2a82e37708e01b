#pragma once
// Umbrella header: the method (ironbag::core) and the file readers (ironbag::io); link
// ironbag::ironbag. The evaluation (ironbag/eval/) and the virtual sensor (ironbag/sim/) have
// headers and targets of their own.
#include "ironbag/bag/codebook.hpp"
#include "ironbag/bag/signature.hpp"
#include "ironbag/bag/standardise.hpp"
#include "ironbag/bag/whitening.hpp"
#include "ironbag/classify/classifier.hpp"
#include "ironbag/classify/knn.hpp"
#include "ironbag/classify/model.hpp"
#include "ironbag/classify/model_file.hpp"
#include "ironbag/classify/neighbour_index.hpp"
#include "ironbag/classify/outlier.hpp"
#include "ironbag/classify/trainer.hpp"
#include "ironbag/core/config.hpp"
#include "ironbag/core/error.hpp"
#include "ironbag/core/types.hpp"
#include "ironbag/core/version.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/dataset.hpp"
#include "ironbag/iron/descriptor.hpp"
#include "ironbag/ndt/ndt_map.hpp"
