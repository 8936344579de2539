#pragma once
// Label sets from the review window (Validation menu): drawing a new set of images from the
// open recording (the paper labels 800), and opening a set in the labelling window under an
// annotator's name. The sets live in the object registry's database (eval::LabelStore).
#include <QString>

#include "io/sequence.h"

class QWidget;

namespace hocap::studio {

// Asks for a name and a count and draws the images; returns what to say in the status bar
// (empty when nothing was made: cancelled, or the error was shown).
QString newLabelSetFrom(QWidget* parent, const io::Sequence& seq);

// Asks for a set and an annotator and opens a LabellingWindow on them.
void openLabelling(QWidget* parent);

}  // namespace hocap::studio
