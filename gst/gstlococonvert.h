/* gst-locomotion: the metas (gst-libs) to and from the core's types, in one place for every
 * element.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/gst.h>
#include <gst/locomotion/locomotion.h>
#include <locomotion/background.hpp>
#include <locomotion/decoder.hpp>
#include <locomotion/flow.hpp>
#include <locomotion/overlay.hpp>
#include <locomotion/tracker.hpp>
#include <opencv2/core.hpp>

#include <vector>

/* A foreground blob of the bgsub work image, scaled by (sx, sy) into frame pixels. */
GstLocoBlob loco_blob_to_meta (const locomotion::Blob &blob, double sx, double sy);

/* A blob of a mask meta as the tracker takes it (frame pixels). */
locomotion::Blob loco_blob_from_meta (const GstLocoBlob &blob);

/* A tracker's track as a track meta entry; image coordinates scaled by (sx, sy) from the tracker's
 * frame to the buffer's. */
GstLocoTrack loco_track_to_meta (const locomotion::Track &track, double sx, double sy);

/* The smallest whole-pixel box covering a track's (possibly fractional) box. */
cv::Rect loco_track_box (const GstLocoTrack &track);

/* Whether every number the decoder reads from a track is finite and its height positive (a meta
 * from elsewhere may not be). */
bool loco_track_is_decodable (const GstLocoTrack &track);

/* A confirmed or lost track as the decoder observes it, without flow. */
locomotion::TrackObservation loco_track_observation (const GstLocoTrack &track);

/* Bytes of a flow meta's data buffer holding these fields. */
gsize loco_flow_fields_data_size (const std::vector<locomotion::FlowField> &fields);

/* Packs fields (one per track, tracking_ids in the same order) into data (mapped for writing,
 * loco_flow_fields_data_size bytes) and describes them in out, for gst_buffer_add_loco_flow_meta.
 * Returns the bytes used. */
gsize loco_flow_fields_to_meta (const std::vector<locomotion::FlowField> &fields,
    const std::vector<guint> &tracking_ids, guint8 *data, std::vector<GstLocoFlowField> &out);

/* Field `index` of a flow meta (its data mapped as map) into the core's grid, in pixels of this
 * frame; false when the field is empty, absurdly large, not a grid, or does not lie within its
 * data. After videoscale the steps may be fractional: the grid takes the nearest whole step. */
bool loco_flow_field_from_meta (
    const GstLocoFlowMeta *meta, const GstMapInfo &map, guint index, locomotion::FlowField &field);

/* Field `index` of a flow meta as the overlay draws it, its grid as in the meta (fractional steps
 * kept), over vectors and validity read into the storage given; false when the field does not
 * lie within its data. */
bool loco_flow_view_from_meta (const GstLocoFlowMeta *meta, const GstMapInfo &map, guint index,
    std::vector<cv::Point2f> &vectors, std::vector<std::uint8_t> &valid,
    locomotion::FlowGridView &view);

/* A decoded track as a state meta entry. */
GstLocoState loco_state_to_meta (const locomotion::DecodedTrack &track);

/* A state meta entry into an overlay person (mode, phase, state, confidence, pose); throws
 * std::runtime_error on values no decoder writes. */
void loco_state_to_overlay (const GstLocoState &state, locomotion::OverlayPerson &person);
