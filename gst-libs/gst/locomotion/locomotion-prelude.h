/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gst-locomotion metadata library
 * Copyright (C) 2026 gst-locomotion developers
 *
 * This library is free software; you can redistribute it and/or modify it under the terms of the
 * GNU Library General Public License as published by the Free Software Foundation; either
 * version 2 of the License, or (at your option) any later version.
 */
#pragma once

#include <gst/gst.h>

#ifndef GST_LOCOMOTION_API
#ifdef BUILDING_GST_LOCOMOTION
#define GST_LOCOMOTION_API GST_API_EXPORT
#else
#define GST_LOCOMOTION_API GST_API_IMPORT
#endif
#endif
